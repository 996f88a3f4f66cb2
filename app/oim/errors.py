"""The one exception type for a user's mistake: the CLI prints it as one line, the viewer in a message."""


class OimError(Exception):
    """Something the user can fix: a bad file, a bad option, a missing driver.

    The message is complete and names the file when there is one; no traceback is shown.
    """
