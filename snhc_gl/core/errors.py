"""The one exception type for user mistakes: the CLI prints its message on one line, exit 2."""


class SnhcError(Exception):
    """Bad input or a request that cannot be met; the message says what is wrong and what to do."""
