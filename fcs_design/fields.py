"""Reading typed fields out of parsed YAML, with one-line errors.

Every reader takes the mapping, the key, the file and the dotted field path, and
raises :class:`~fcs_design.errors.InputError` saying what was expected and what
was found. Unknown keys are refused, so that a typo never passes silently.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from fcs_design.errors import InputError, excerpt

__all__ = ["Fields", "load_yaml", "read_input", "real_number", "MAX_INPUT_BYTES", "MAX_YAML_DEPTH", "MAX_YAML_NODES"]

_MISSING = object()

# Input is bounded so that no file can take the machine down. A problem file with
# a few thousand conditions, each with its own state-space matrices, is well under
# a megabyte; a derivative table of 10 000 rows is about 1.5 MB.
MAX_INPUT_BYTES = 4 * 2**20          # per problem, aircraft or table file
MAX_YAML_DEPTH = 32                  # nesting of lists and mappings (a problem file needs 6)
MAX_YAML_NODES = 1_000_000           # values after expanding every alias (anchors/aliases)


def read_input(path, what="file", limit=None):
    """The text of a regular file of at most ``limit`` bytes (UTF-8, a BOM allowed).

    Devices, FIFOs, sockets and folders are refused from ``os.stat`` before they are
    opened (a FIFO would block, ``/dev/zero`` never ends); the file is then opened
    non-blocking and checked again, so that a file swapped in between cannot block.

    Raises
    ------
    InputError
        Naming the file: missing or unreadable, not a regular file, too large, not UTF-8.
    """
    import stat

    path = Path(path)
    limit = MAX_INPUT_BYTES if limit is None else limit
    try:
        st = os.stat(path)
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror}", file=path) from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"cannot read {what}: expected a regular file, got {_file_kind(st.st_mode)}",
                         file=path)
    if st.st_size > limit:
        raise InputError(f"cannot read {what}: {st.st_size} bytes is more than the limit of "
                         f"{_bytes(limit)}", file=path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
        with os.fdopen(fd, "rb") as stream:
            if not stat.S_ISREG(os.fstat(stream.fileno()).st_mode):
                raise InputError(f"cannot read {what}: expected a regular file", file=path)
            data = stream.read(limit + 1)
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror}", file=path) from None
    if len(data) > limit:
        raise InputError(f"cannot read {what}: more than the limit of {_bytes(limit)}", file=path)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"cannot read {what}: not UTF-8 text (byte {exc.start})", file=path) from None


def _bytes(n):
    return f"{n // 2**20} MiB" if n % 2**20 == 0 else f"{n} bytes"


def _file_kind(mode):
    import stat

    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "a special file"


# YAML 1.2's core schema reads 6e1, 1e-3 and 1.0e5 as numbers; PyYAML's YAML 1.1 resolver reads
# them as strings (it wants a dot and a signed exponent), which no user could guess.
_EXPONENT_FLOAT = r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"


def _loader_class():
    """PyYAML's safe loader (its C one, libyaml, where installed) that refuses duplicate keys.

    Nesting and the number of values are bounded before composing (:func:`_prescan`):
    libyaml composes recursively in C, where a file of a million ``[`` would crash the
    interpreter, and composing a few million values takes minutes before any check could
    refuse them. Exponent floats without a dot are numbers (YAML 1.2).
    """
    import re

    import yaml

    class Refused(yaml.MarkedYAMLError):
        pass

    class Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
        def construct_mapping(self, node, deep=False):
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                    seen.add(key)
                except TypeError:       # an unhashable key: SafeLoader says so below
                    continue
                if duplicate:
                    raise Refused(problem=f"duplicate key {excerpt(key)} (the last would silently win)",
                                  problem_mark=key_node.start_mark)
            return super().construct_mapping(node, deep)

    Loader.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(_EXPONENT_FLOAT),
                                 list("-+0123456789."))
    return Loader, Refused


def _prescan(text, loader_class, refused):
    """Walk the parser's events once, refusing deep nesting and too many values before composing.

    Counts every value as written (an alias counts once here; :func:`_check_expansion`
    counts what aliases expand to) and stops at the first bound passed, so that a 4 MiB
    file of two million values is refused after one million, in about two seconds.

    Returns
    -------
    dict
        For each top-level key whose value is a list, its number of items (so that a
        caller can bound, say, the conditions before anything is composed).
    """
    import yaml

    starts = (yaml.SequenceStartEvent, yaml.MappingStartEvent)
    ends = (yaml.SequenceEndEvent, yaml.MappingEndEvent)
    values = (yaml.ScalarEvent, yaml.AliasEvent) + starts
    loader = loader_class(text)
    lengths = {}
    stack = []           # per open collection: [is a mapping, values seen in it, its key in the top mapping]
    try:
        count = 0
        while True:
            event = loader.get_event()
            if isinstance(event, values):
                count += 1
                if count > MAX_YAML_NODES:
                    raise refused(problem=f"more than {MAX_YAML_NODES} values", problem_mark=event.start_mark)
                key = None
                if stack:
                    parent = stack[-1]
                    parent[1] += 1
                    if len(stack) == 1 and parent[0]:
                        if parent[1] % 2 == 1:            # a key of the top-level mapping
                            parent[2] = event.value if isinstance(event, yaml.ScalarEvent) else None
                        else:
                            key = parent[2]
                    elif len(stack) == 2 and stack[1][2] is not None:    # an item of a top-level list
                        lengths[stack[1][2]] = lengths.get(stack[1][2], 0) + 1
                if isinstance(event, starts):
                    if len(stack) >= MAX_YAML_DEPTH:
                        raise refused(problem=f"nested more than {MAX_YAML_DEPTH} levels deep",
                                      problem_mark=event.start_mark)
                    is_list = isinstance(event, yaml.SequenceStartEvent)
                    stack.append([not is_list, 0, key if is_list and key is not None else None])
                    if stack[-1][2] is not None:
                        lengths.setdefault(key, 0)
            elif isinstance(event, ends):
                stack.pop()
            elif isinstance(event, yaml.StreamEndEvent):
                return lengths
    finally:
        loader.dispose()


def _check_expansion(root, refused):
    """Refuse a node graph whose aliases expand beyond MAX_YAML_NODES or MAX_YAML_DEPTH, or loop."""
    import yaml

    def children(node):
        if isinstance(node, yaml.SequenceNode):
            return node.value
        if isinstance(node, yaml.MappingNode):
            return [n for pair in node.value for n in pair]
        return ()

    size, depth, open_ = {}, {}, set()
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            open_.discard(key)
            kids = children(node)
            size[key] = 1 + sum(size[id(c)] for c in kids)
            depth[key] = 1 + max((depth[id(c)] for c in kids), default=0)
            if size[key] > MAX_YAML_NODES:
                raise refused(problem=f"more than {MAX_YAML_NODES} values once its aliases are expanded",
                              problem_mark=node.start_mark)
            if depth[key] > MAX_YAML_DEPTH:
                raise refused(problem=f"nested more than {MAX_YAML_DEPTH} levels deep once its aliases are "
                                      "expanded", problem_mark=node.start_mark)
            continue
        if key in size:
            continue
        if key in open_:
            raise refused(problem="an alias refers to a value that contains it", problem_mark=node.start_mark)
        open_.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in children(node) if id(c) not in size)


def load_yaml(path, what="file", check_lengths=None):
    """Parse a YAML file into a mapping, or raise InputError naming the file.

    The file must be a regular file of at most :data:`MAX_INPUT_BYTES`; duplicate keys,
    nesting deeper than :data:`MAX_YAML_DEPTH` and aliases expanding to more than
    :data:`MAX_YAML_NODES` values are refused. ``check_lengths``, if given, is called with
    {top-level key: number of items} of the top-level lists before anything is composed
    (it raises to refuse).
    """
    import yaml

    path = Path(path)
    text = read_input(path, what)
    Loader, Refused = _loader_class()
    loader = None
    try:
        lengths = _prescan(text, Loader, Refused)
        if check_lengths is not None:
            check_lengths(lengths)
        loader = Loader(text)
        node = loader.get_single_node()
        if node is not None:
            _check_expansion(node, Refused)
        data = None if node is None else loader.construct_document(node)
    except InputError:             # a caller's check_lengths refusal, already one line
        raise
    except Refused as exc:
        mark = exc.problem_mark
        raise InputError(f"{exc.problem} at line {mark.line + 1}, column {mark.column + 1}", file=path) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or _reader_problem(exc) or "invalid YAML"
        if "maximum nesting depth" in str(problem):
            # libyaml 0.2.5 and later (PyYAML 6.0.5's wheels) stop at 1000 levels while scanning,
            # before the events reach the depth check above: the same refusal, said the same way
            raise InputError(f"nested more than {MAX_YAML_DEPTH} levels deep{where}", file=path) from None
        raise InputError(f"YAML syntax error{where}: {excerpt(problem)}", file=path) from None
    except ValueError as exc:      # e.g. an integer of more than 4300 digits (Python's own limit)
        raise InputError(f"cannot read a value: {excerpt(str(exc))}", file=path) from None
    except RecursionError:
        raise InputError(f"nested too deeply (limit {MAX_YAML_DEPTH} levels)", file=path) from None
    finally:
        if loader is not None:
            loader.dispose()
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping at the top level, got {_kind(data)}", file=path)
    return data


def _reader_problem(exc):
    """A reader error's own words (a NUL byte, a control character): PyYAML gives it no ``problem``."""
    reason = getattr(exc, "reason", None)
    if reason is None:
        return None
    position = getattr(exc, "position", None)
    return f"{reason} (character {position + 1})" if isinstance(position, int) else str(reason)


def _kind(value):
    return {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean",
            type(None): "nothing"}.get(type(value), type(value).__name__)


class Fields:
    """A mapping being read, with its location for error messages.

    Parameters
    ----------
    data : dict
        The parsed mapping.
    file : str or pathlib.Path
        File it came from.
    path : str
        Dotted field path of the mapping itself ('' at the top level).
    allowed : iterable of str
        Every key the reader understands; any other key is an error.

    Examples
    --------
    >>> f = Fields({"mach": 0.8}, "p.yaml", "conditions[0]", allowed=("mach", "name"))
    >>> f.number("mach", low=0.0, low_inclusive=False)
    0.8
    >>> f.number("altitude_m", default=None) is None
    True
    """

    def __init__(self, data, file, path="", allowed=()):
        if not isinstance(data, dict):
            raise InputError(f"expected a mapping, got {_kind(data)}", file=file, field=path or None)
        self.data, self.file, self.path = data, file, path
        unknown = [k for k in data if k not in allowed]
        if unknown:
            shown = excerpt(unknown[0], limit=40)
            raise InputError(f"unknown key {shown}; expected one of " + ", ".join(allowed),
                             file=file, field=self.field(shown.strip("'")))

    def field(self, key):
        """Dotted path of ``key`` under this mapping."""
        return f"{self.path}.{key}" if self.path else key

    def error(self, key, message):
        """An InputError located at ``key``."""
        return InputError(message, file=self.file, field=self.field(key))

    def has(self, key):
        return key in self.data

    def raw(self, key, default=_MISSING):
        if key not in self.data:
            if default is _MISSING:
                raise self.error(key, "required field is missing")
            return default
        return self.data[key]

    def number(self, key, default=_MISSING, low=None, high=None, low_inclusive=True,
               high_inclusive=True, unit=""):
        """A finite real number, optionally within [low, high] (booleans are not numbers)."""
        value = self.raw(key, default)
        if value is default and key not in self.data:
            return value
        bounds = _range(low, high, low_inclusive, high_inclusive, unit, key)
        x = real_number(value)
        if x is None:
            raise self.error(key, f"expected a finite number{f' ({bounds})' if bounds else ''}, got "
                                  f"{excerpt(value)}")
        below = low is not None and (x < low or (x == low and not low_inclusive))
        above = high is not None and (x > high or (x == high and not high_inclusive))
        if below or above:
            raise self.error(key, f"expected {bounds}, got {x:g}")
        return x

    def integer(self, key, default=_MISSING, low=None, high=None):
        """A whole number within [low, high] (``2.7`` and ``true`` are refused; ``500.0`` reads as 500)."""
        value = self.raw(key, default)
        if value is default and key not in self.data:
            return value
        bounds = _range(low, high, True, True, "", key)
        x = real_number(value)
        if x is None or not x.is_integer():
            raise self.error(key, f"expected a whole number ({bounds}), got {excerpt(value)}")
        if (low is not None and x < low) or (high is not None and x > high):
            raise self.error(key, f"expected {bounds}, got {x:g}")
        return int(x)

    def string(self, key, default=_MISSING, choices=None):
        """A string, optionally one of ``choices``."""
        value = self.raw(key, default)
        if value is default and key not in self.data:
            return value
        if isinstance(value, (int, float)) and not isinstance(value, bool) and choices:
            value = excerpt(value)  # YAML reads a bare class like 1 as a number
        if not isinstance(value, str):
            raise self.error(key, f"expected a string, got {_kind(value)}")
        if choices is not None and value not in choices:
            raise self.error(key, f"expected one of {', '.join(choices)}, got {excerpt(value)}")
        return value

    def mapping(self, key, allowed, default=_MISSING):
        """A nested mapping read with its own allowed keys."""
        value = self.raw(key, default)
        if value is default and key not in self.data:
            return value
        return Fields(value, self.file, self.field(key), allowed)

    def items(self, key, default=_MISSING):
        """A list; returns (field path, item) pairs."""
        value = self.raw(key, default)
        if value is default and key not in self.data:
            return value
        if not isinstance(value, list):
            raise self.error(key, f"expected a list, got {_kind(value)}")
        return [(f"{self.field(key)}[{i}]", item) for i, item in enumerate(value)]

    def path_(self, key, default=_MISSING):
        """A file path, relative to this file's folder."""
        value = self.string(key, default)
        if value is default and key not in self.data:
            return value
        return Path(os.path.normpath(Path(self.file).parent / value))


def real_number(value):
    """``value`` as a float if it is a finite real number (not a boolean, not a 400-digit integer), else None.

    Any real number type is a number: numpy's scalars (``np.float32(0.8)``) from a
    problem built in code as much as Python's own.

    >>> import numpy as np
    >>> real_number(np.float32(0.5)), real_number(True), real_number("6e1")
    (0.5, None, None)
    """
    import numbers

    if isinstance(value, bool) or type(value).__name__ == "bool_" or not isinstance(value, numbers.Real):
        return None
    try:
        x = float(value)
    except (OverflowError, ValueError, TypeError):
        return None
    return x if math.isfinite(x) else None


def _range(low, high, low_inc, high_inc, unit, name="value"):
    u = f" {unit}" if unit else ""
    if low is not None and high is not None:
        return f"{low:g} {'<=' if low_inc else '<'} {name} {'<=' if high_inc else '<'} {high:g}{u}"
    if low is not None:
        return f"{name} {'>=' if low_inc else '>'} {low:g}{u}"
    if high is not None:
        return f"{name} {'<=' if high_inc else '<'} {high:g}{u}"
    return ""
