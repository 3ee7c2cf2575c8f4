"""Errors that the command line turns into one `eqsolve: error:` line and exit code 2."""


class InputError(Exception):
    """Bad input: a problem file, a field, or a command-line option at fault.

    str(err) is "FILE: FIELD: what is wrong" (FILE may be "command line").
    """

    def __init__(self, file, field, message):
        self.file = str(file)
        self.field = str(field)
        self.message = str(message)
        super().__init__(f"{self.file}: {self.field}: {self.message}")
