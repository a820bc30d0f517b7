"""Errors that reach the user as one line."""


class RockcutError(Exception):
    """Any error the command line reports as a single line (no traceback)."""


class CaseError(RockcutError, ValueError):
    """A study file is missing a field, or a field has the wrong type or is out of range.

    The message names the file, the field, the value found and what is allowed, so that the user
    can fix the file without reading code.
    """

    def __init__(self, file, field, value, allowed):
        self.file, self.field, self.value, self.allowed = str(file), field, value, allowed
        super().__init__(f"{self.file}: field '{field}' = {value!r}: {allowed}")
