"""The one error type a verb raises to refuse: ``main`` prints it and exits 1, no traceback."""

from __future__ import annotations


class CliError(Exception):
    """A refusal or failure the user should read; the message says what and why.

    ros2cli's verbs return such a message as a string, which ``sys.exit`` prints on stderr with
    exit status 1; raising this does the same here.
    """
