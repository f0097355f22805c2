"""Helpers shared by the verbs: the ament index, interfaces, a short-lived CLI node, messages.

``ament`` and ``interfaces``: what is installed; ``graph``: the CLI node and waiting on the
graph; ``message``: messages to and from YAML and CSV; ``arguments``: options the verbs share;
``defaults``: every default wait and limit; ``errors``: the refusal a verb raises.
"""
