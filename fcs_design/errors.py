"""Errors raised for bad input.

Every problem with what a user hands us (a file, a field of it, a value out of
range) is an :class:`InputError`. It subclasses :class:`ValueError` and renders
as one line naming the file, the field and what was expected against what was
found, which the command-line tools print before exiting with code 2.
"""

from __future__ import annotations

__all__ = ["InputError", "OutputError", "Interrupted", "excerpt"]

EXCERPT_CHARS = 60


class InputError(ValueError):
    """Bad user input, located by file and field.

    Parameters
    ----------
    message : str
        What is wrong, saying what was expected and what was found.
    file : str or os.PathLike, optional
        The file the input came from.
    field : str, optional
        Dotted path of the offending field, e.g. ``conditions[0].altitude_m``.

    Examples
    --------
    >>> err = InputError("expected 0 < mach <= 5, got -0.3",
    ...                  file="problems/x.yaml", field="conditions[1].mach")
    >>> str(err)
    'problems/x.yaml: conditions[1].mach: expected 0 < mach <= 5, got -0.3'
    """

    def __init__(self, message, file=None, field=None):
        self.message = str(message)
        self.file = None if file is None else str(file)
        self.field = field
        super().__init__(self.message)

    def located(self, file=None, field_prefix=None):
        """Return a copy with the file set (if unset) and the field prefixed."""
        field = self.field
        if field_prefix:
            field = field_prefix if not field else f"{field_prefix}.{field}"
        return InputError(self.message, file=self.file or file, field=field)

    def __str__(self):
        parts = [p for p in (self.file, self.field) if p]
        return ": ".join(parts + [self.message]).replace("\n", " ")


def excerpt(value, limit=EXCERPT_CHARS):
    """A short, bounded rendering of a user's value for an error message.

    Never renders more than ``limit`` characters, and never walks more than a few
    items of a container, so that a huge or self-repeating value (YAML aliases)
    costs nothing to mention. Huge integers are described, not converted.

    Examples
    --------
    >>> excerpt("fast")
    "'fast'"
    >>> excerpt(list(range(1000)))
    '[0, 1, 2, 3, ...] (a list of 1000 items)'
    >>> excerpt(10**400)
    'an integer of about 401 digits'
    """
    import reprlib

    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        digits = int((value.bit_length() - 1) * 0.30102999566) + 1      # 10**(digits-1) <= |value| * (1 + tiny)
        if value.bit_length() < 100_000 and abs(value) >= 10**digits:
            digits += 1
        return f"an integer of about {digits} digits"
    r = reprlib.Repr()
    r.maxlevel, r.maxlist, r.maxtuple, r.maxdict, r.maxset = 2, 4, 4, 4, 4
    r.maxstring, r.maxother, r.maxlong = limit, limit, 40
    r.repr_int = lambda x, level: (repr(x) if x.bit_length() <= 128 else "<huge integer>")
    text = r.repr(value)
    if isinstance(value, (list, tuple, dict)) and len(value) > 4:
        text += f" (a {type(value).__name__} of {len(value)} items)"
    if len(text) > limit + 30:
        text = text[:limit] + "..."
    return text.replace("\n", " ")


class OutputError(Exception):
    """The output set could not be written (no space, no permission); the previous set is untouched.

    The command-line tools print it as one line and exit with code 3.
    """


class Interrupted(KeyboardInterrupt):
    """Ctrl-C while an output set was being written, saying in which state it left the folder.

    ``written`` is True when the new set was already swapped in (it is complete and in
    place), False when the previous set is untouched.
    """

    def __init__(self, folder, written):
        self.folder, self.written = str(folder), bool(written)
        super().__init__(self.folder)
