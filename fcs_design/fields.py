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
                         f"{limit // 2**20} MiB", file=path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
        with os.fdopen(fd, "rb") as stream:
            if not stat.S_ISREG(os.fstat(stream.fileno()).st_mode):
                raise InputError(f"cannot read {what}: expected a regular file", file=path)
            data = stream.read(limit + 1)
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror}", file=path) from None
    if len(data) > limit:
        raise InputError(f"cannot read {what}: more than the limit of {limit // 2**20} MiB", file=path)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"cannot read {what}: not UTF-8 text (byte {exc.start})", file=path) from None


def _file_kind(mode):
    import stat

    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "a special file"


def _loader_class():
    """A SafeLoader that refuses duplicate keys and bounds nesting and alias expansion."""
    import yaml

    class Refused(yaml.MarkedYAMLError):
        pass

    class Loader(yaml.SafeLoader):
        depth = 0

        def compose_node(self, parent, index):
            self.depth += 1
            try:
                if self.depth > MAX_YAML_DEPTH:
                    raise Refused(problem=f"nested more than {MAX_YAML_DEPTH} levels deep",
                                  problem_mark=self.peek_event().start_mark)
                return super().compose_node(parent, index)
            finally:
                self.depth -= 1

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

    return Loader, Refused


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


def load_yaml(path, what="file"):
    """Parse a YAML file into a mapping, or raise InputError naming the file.

    The file must be a regular file of at most :data:`MAX_INPUT_BYTES`; duplicate keys,
    nesting deeper than :data:`MAX_YAML_DEPTH` and aliases expanding to more than
    :data:`MAX_YAML_NODES` values are refused.
    """
    import yaml

    path = Path(path)
    text = read_input(path, what)
    Loader, Refused = _loader_class()
    loader = Loader(text)
    try:
        node = loader.get_single_node()
        if node is not None:
            _check_expansion(node, Refused)
        data = None if node is None else loader.construct_document(node)
    except Refused as exc:
        mark = exc.problem_mark
        raise InputError(f"{exc.problem} at line {mark.line + 1}, column {mark.column + 1}", file=path) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise InputError(f"YAML syntax error{where}: {excerpt(problem)}", file=path) from None
    except ValueError as exc:      # e.g. an integer of more than 4300 digits (Python's own limit)
        raise InputError(f"cannot read a value: {excerpt(str(exc))}", file=path) from None
    except RecursionError:
        raise InputError(f"nested too deeply (limit {MAX_YAML_DEPTH} levels)", file=path) from None
    finally:
        loader.dispose()
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping at the top level, got {_kind(data)}", file=path)
    return data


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
    """``value`` as a float if it is a finite real number (not a boolean, not a 400-digit integer), else None."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        x = float(value)
    except OverflowError:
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
