"""Helpers shared by the verbs: the ament index, a short-lived CLI node, message conversion."""
