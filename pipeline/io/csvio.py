"""Robust loading of comma-separated measurement tables.

The lab's CSV files and VECTO's CSV-type formats (``.vmap``, ``.vfld``, ``.vtlm``, ``.vacc``, ``.vdri``)
share one grammar (VECTO user manual, ``5-input-and-output-files/CSV.md``):

- exactly one header line, fields separated by ``,`` and a ``.`` decimal mark, no thousands separator;
- ``#`` starts a comment that runs to the end of the line (whole-line comments are skipped);
- whitespace around fields is stripped, so columns may be padded for alignment.

This module turns the bytes of such a file into a :class:`CsvTable` of stripped text cells and converts
selected columns to numbers.  It copes with a UTF-8 byte-order mark, UTF-16 files with a BOM, Windows-1252
text (recorded as a warning), CRLF/CR line endings, blank lines and trailing empty fields.  Whole-file
problems (missing, empty, undecodable, header only, wrong delimiter) raise :class:`~pipeline.errors.InputError`
at once; cell problems (non-numeric text, rows cut short) are collected so the user sees all of them.

Row numbers are 1-based *data* rows: row 1 is the first data line after the header, comment and blank
lines are not counted.  :attr:`CsvTable.lines` keeps the file line of every data row for messages.
"""
from __future__ import annotations

import codecs
import csv
import os
import re
import stat
from dataclasses import dataclass, field
from operator import itemgetter
from pathlib import Path
from typing import Iterable, Mapping, Sequence

from ..errors import EXCERPT_CHARS, Collector, InputError, Violation, excerpt, file_violation

#: Cells read as "no value" (they become NaN and are reported by the schema's ``no NaN`` rule).
MISSING_TOKENS = frozenset({"", "nan", "na", "n/a", "null", "none", "-nan"})

#: A plain decimal number: optional sign, digits with an optional ``.`` part, optional exponent.
#: ``inf``, thousands separators, decimal commas, units and underscores are rejected on purpose.
_NUMBER_RE = re.compile(r"^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$")

_LINE_SPLIT_RE = re.compile(r"\r\n|\r|\n")

#: A whole column of plain decimal numbers, one per line (cells hold no line breaks): checked at once.
#: The number matches a cell in one way only (``\d+(?:\.\d*)?`` is ``\d+\.?\d*``) and the repetition is
#: possessive (a cell is never given back), so a column is accepted or rejected in linear time.
_NUMBER_COLUMN_RE = re.compile(r"(?:[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?\n)*+"
                               r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")

#: Candidate wrong delimiters, with the name shown to the user.
_OTHER_DELIMITERS = ((";", "';' (semicolon)"), ("\t", "tab"), ("|", "'|' (pipe)"))


@dataclass
class CsvTable:
    """Text cells of a CSV file after comment removal and whitespace stripping.

    Attributes
    ----------
    path : str
        The file as given by the caller.
    header : list of str
        Header cells, stripped (units in brackets kept).
    cells : list of list of str
        One list of stripped cells per data row (rows may be shorter or longer than the header).
    lines : numpy.ndarray
        1-based file line of every data row.
    encoding : str
        Encoding used to decode the file (``utf-8``, ``utf-16`` or ``cp1252``).
    bom : bool
        Whether the file started with a byte-order mark.
    newline : str
        ``"LF"``, ``"CRLF"``, ``"CR"``, ``"mixed"`` or ``"none"`` (single line without newline).
    comment_lines, blank_lines : int
        Number of whole-line comments and blank lines skipped (header excluded).
    header_line : int
        1-based file line of the header.
    warnings : list of str
        Non-fatal remarks (e.g. Windows-1252 fallback), stored in the artifact metadata.
    """

    path: str
    header: list[str]
    cells: list[list[str]]
    lines: np.ndarray
    encoding: str = "utf-8"
    bom: bool = False
    newline: str = "LF"
    comment_lines: int = 0
    blank_lines: int = 0
    header_line: int = 1
    warnings: list[str] = field(default_factory=list)

    @property
    def n_rows(self) -> int:
        return len(self.cells)

    @property
    def rows(self) -> np.ndarray:
        """1-based data row numbers."""
        import numpy as np

        return np.arange(1, self.n_rows + 1)

    @property
    def lines_shifted(self) -> bool:
        """True when data row ``r`` is *not* on file line ``r + 1`` (comments or blank lines present)."""
        return self.n_rows > 0 and int(self.lines[-1]) != self.n_rows + 1

    def meta(self) -> dict:
        """Reader metadata describing how the file was parsed."""
        return {
            "path": self.path,
            "encoding": self.encoding,
            "bom": self.bom,
            "newline": self.newline,
            "comment_lines": self.comment_lines,
            "blank_lines": self.blank_lines,
            "n_rows": self.n_rows,
            "warnings": list(self.warnings),
        }


# ---------------------------------------------------------------------------------------------- text

def read_text(path: str | Path) -> tuple[str, dict]:
    """Decode a text file, returning ``(text, info)`` with ``info`` keys ``encoding`` and ``bom``.

    UTF-8 (with or without BOM) and UTF-16 with a BOM are accepted; other bytes are decoded as
    Windows-1252 (the encoding of older VECTO/Excel exports) with a warning.  NUL bytes without a UTF-16
    BOM mean a binary file.  Raises :class:`InputError` when the file is missing, a folder, unreadable,
    empty or not text.
    """
    p = Path(path)
    if not p.exists():
        raise file_violation(path, "file exists", value="no such file")
    if p.is_dir():
        raise file_violation(path, "path is a file, not a folder")
    try:
        mode = os.stat(p).st_mode
    except OSError as exc:
        raise file_violation(path, "file is readable", value=exc.strerror or type(exc).__name__) from None
    if not stat.S_ISREG(mode):  # a FIFO or device would block or never end
        raise file_violation(path, "path is a regular file (not a pipe, socket or device)")
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise file_violation(path, "file is readable", value=exc.strerror or type(exc).__name__) from None
    info: dict = {"encoding": "utf-8", "bom": False, "warnings": []}
    if data.startswith(codecs.BOM_UTF8):
        info["bom"] = True
        data = data[len(codecs.BOM_UTF8):]
    elif data.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        info.update(encoding="utf-16", bom=True)
        try:
            return data.decode("utf-16"), info
        except UnicodeDecodeError as exc:
            raise file_violation(path, "valid UTF-16 text", value=f"undecodable bytes at offset {exc.start}") from None
    if not data.strip():
        raise file_violation(path, "file is not empty", value="0 bytes" if not data else "only whitespace")
    if b"\x00" in data:
        offset = data.index(b"\x00")
        raise file_violation(
            path, "plain text file (UTF-8 or Windows-1252)",
            value=f"NUL byte at offset {offset}: binary file or UTF-16 without byte-order mark",
        )
    try:
        return data.decode("utf-8"), info
    except UnicodeDecodeError as exc:
        bad = data[exc.start:exc.start + 1].hex()
        try:
            text = data.decode("cp1252")
        except UnicodeDecodeError:
            raise file_violation(
                path, "text encoding UTF-8 or Windows-1252", value=f"byte 0x{bad} at offset {exc.start}"
            ) from None
        info["encoding"] = "cp1252"
        info["warnings"].append(
            f"not valid UTF-8 (byte 0x{bad} at offset {exc.start}); decoded as Windows-1252"
        )
        return text, info


def _newline_style(text: str) -> str:
    crlf = text.count("\r\n")
    cr = text.count("\r") - crlf
    lf = text.count("\n") - crlf
    kinds = [name for name, n in (("CRLF", crlf), ("CR", cr), ("LF", lf)) if n]
    if not kinds:
        return "none"
    return kinds[0] if len(kinds) == 1 else "mixed"


def _strip_comment(line: str) -> str:
    """Drop everything from the first ``#`` outside double quotes (VECTO CSV comment rule)."""
    if "#" not in line:
        return line
    if '"' not in line:
        return line[: line.index("#")]
    quoted = False
    for i, ch in enumerate(line):
        if ch == '"':
            quoted = not quoted
        elif ch == "#" and not quoted:
            return line[:i]
    return line


def _split(line: str) -> list[str]:
    if '"' not in line:  # no quoting: the csv module would split at every comma too (and is slower)
        return list(map(str.strip, line.split(",")))
    row = next(csv.reader([line], delimiter=",", quotechar='"', skipinitialspace=False), [])
    return [c.strip() for c in row]


# ---------------------------------------------------------------------------------------------- table


def read_csv_table(path: str | Path, min_columns: int = 1, expected: Sequence[str] = ()) -> CsvTable:
    """Read a comma-separated file into a :class:`CsvTable`.

    Parameters
    ----------
    path : str or Path
        File to read.
    min_columns : int
        Number of columns the caller needs at least; a header with fewer fields triggers the
        wrong-delimiter diagnosis.
    expected : sequence of str
        Expected column names, only used to word the messages.

    Raises
    ------
    InputError
        Missing/unreadable/empty/undecodable file, no header, no data rows (header only: truncated file),
        fields separated by another delimiter than ``,``.
    """
    import numpy as np

    text, info = read_text(path)
    newline = _newline_style(text)
    raw_lines = _LINE_SPLIT_RE.split(text)
    if raw_lines and raw_lines[-1] == "":
        raw_lines.pop()

    header: list[str] | None = None
    header_raw = ""
    header_line = 0
    cells: list[list[str]] = []
    raw_data: list[str] = []
    lines: list[int] = []
    comments = blanks = 0
    for number, raw in enumerate(raw_lines, start=1):
        content = _strip_comment(raw)
        if not content.strip():
            if raw.strip():
                comments += 1
            else:
                blanks += 1
            continue
        if header is None:
            header = _split(content)
            header_raw = content
            header_line = number
            continue
        row = _split(content)
        if not any(row):  # a line of bare commas (spreadsheet export): treat as blank
            blanks += 1
            continue
        cells.append(row)
        raw_data.append(content)
        lines.append(number)

    want = ", ".join(expected) if expected else f"{min_columns} or more columns"
    if header is None:
        raise file_violation(
            path, "file has a header line and data rows", value="only comments or blank lines"
        )
    _check_delimiter(path, header, header_raw, raw_data, min_columns, want)
    # trailing empty header cells come from trailing commas: ignore them
    while header and header[-1] == "" and len(header) > 1:
        header.pop()
    if not cells:
        raise file_violation(
            path, "data rows after the header line (file truncated after the header?)",
            value=f"header only: {excerpt(', '.join(header))}",
        )
    warnings = list(info["warnings"])
    table = CsvTable(
        path=str(path), header=header, cells=cells, lines=np.asarray(lines, dtype=np.int64),
        encoding=info["encoding"], bom=info["bom"], newline=newline, comment_lines=comments,
        blank_lines=blanks, header_line=header_line, warnings=warnings,
    )
    return table


def _check_delimiter(path, header, header_raw, raw_data, min_columns, want) -> None:
    """Raise when the file is evidently separated by ``;``, tab or ``|`` instead of ``,``."""
    sample = [header_raw, *raw_data[:20]]
    if len(header) == 1 and min_columns > 1:
        for delim, name in _OTHER_DELIMITERS:
            if delim in header_raw and len(header_raw.split(delim)) >= max(min_columns, 2):
                raise file_violation(
                    path, f"fields separated by ',' (comma), expected columns: {want}",
                    value=f"fields separated by {name}",
                )
        tokens = header_raw.split()
        if len(tokens) >= min_columns and all("," not in s for s in sample):
            raise file_violation(
                path, f"fields separated by ',' (comma), expected columns: {want}",
                value="fields separated by spaces",
            )
        raise file_violation(
            path, f"header line names {min_columns} or more comma-separated columns ({want})",
            value=f"header: {excerpt(header_raw.strip())}",
        )
    # header comma-separated but the data rows use another delimiter
    if raw_data:
        rows = raw_data[:20]
        for delim, name in _OTHER_DELIMITERS:
            if all("," not in r and delim in r for r in rows):
                raise file_violation(
                    path, "data fields separated by ',' like the header",
                    value=f"data rows separated by {name}",
                )


# ---------------------------------------------------------------------------------------------- numbers


def parse_number(text: str) -> float | None:
    """Parse one cell: ``float`` for a number, ``nan`` for an empty/NaN cell, ``None`` if not numeric.

    >>> parse_number(" 1.5e3 "), parse_number(""), parse_number("12 rpm")
    (1500.0, nan, None)
    """
    s = text.strip()
    if s.lower() in MISSING_TOKENS:
        return float("nan")
    if _NUMBER_RE.match(s):
        return float(s)
    return None


def _short(values: Iterable, limit: int = 5) -> str:
    vals = list(dict.fromkeys(str(v) for v in values))
    shown = ", ".join(repr(v) if not _NUMBER_RE.match(v) else v for v in vals[:limit])
    return shown + (f" (+{len(vals) - limit} more)" if len(vals) > limit else "")


def numeric_frame(
    table: CsvTable,
    positions: Mapping[str, int],
    collector: Collector,
    integer_columns: Iterable[str] = (),
    text_columns: Mapping[str, int] | None = None,
    labels: Mapping[str, str] | None = None,
) -> tuple[pd.DataFrame, set[tuple[int, str]]]:
    """Convert the columns of ``table`` at ``positions`` into a float64 frame indexed by data row.

    Parameters
    ----------
    table : CsvTable
        Parsed file.
    positions : mapping canonical column name -> 0-based field position
        Numeric columns to convert.
    collector : Collector
        Receives one violation per column for non-numeric cells, one per column for non-integer values
        in ``integer_columns``, and one for rows with too few fields (file cut mid-row).
    integer_columns : iterable of str
        Columns that must hold whole numbers; converted to int64 when clean.
    text_columns : mapping canonical name -> position, optional
        Columns kept as text (e.g. ``subcycle``, or unexpected columns for the strict-schema check).
    labels : mapping canonical name -> header text, optional
        Header text shown in messages (defaults to the canonical name).

    Returns
    -------
    frame : pandas.DataFrame
        Index = 1-based data rows; numeric cells that were empty or not numbers are NaN.
    reported : set of (row, column)
        Cells already reported here, so the schema check does not report them again as NaN.
    """
    import numpy as np
    import pandas as pd

    labels = dict(labels or {})
    text_columns = dict(text_columns or {})
    rows = table.rows
    reported: set[tuple[int, str]] = set()
    needed = max([*positions.values(), *text_columns.values(), -1]) + 1
    short_rows = [(int(r), len(c)) for r, c in zip(rows, table.cells) if len(c) < needed]
    if short_rows:
        counts = sorted({n for _, n in short_rows})
        last = int(rows[-1])
        cut = [r for r, _ in short_rows]
        hint = " (file cut mid-row?)" if cut == [last] else ""
        collector.add(
            table.path,
            f"every data row has {needed} fields like the header{hint}",
            rows=cut,
            value=f"{'/'.join(map(str, counts))} field(s)",
        )
        for r, n in short_rows:
            for name, pos in {**positions, **text_columns}.items():
                if pos >= n:
                    reported.add((r, name))
    width = len(table.header)
    long_rows = [(int(r), len(c)) for r, c in zip(rows, table.cells)
                 if len(c) > width and any(x != "" for x in c[width:])]
    if long_rows:
        counts = sorted({n for _, n in long_rows})
        collector.add(
            table.path,
            f"every data row has at most {width} fields like the header "
            "(a decimal comma or an unquoted ',' inside a value?)",
            rows=[r for r, _ in long_rows],
            value=f"{'/'.join(map(str, counts))} fields",
        )
    data: dict[str, object] = {}
    nan = float("nan")
    number = _NUMBER_RE.match
    for name, pos in positions.items():
        if not short_rows and table.cells:
            column = list(map(str.strip, map(itemgetter(pos), table.cells)))
            if _NUMBER_COLUMN_RE.fullmatch("\n".join(column)):  # every cell a number: convert at once
                data[name] = np.array(list(map(float, column)), dtype=float)
                continue
        # parse_number, inlined (a cell is either a number or a missing-value token, never both)
        parsed: list[float] = []
        bad_rows, bad_vals = [], []
        for i, row in enumerate(table.cells):
            if pos >= len(row):
                parsed.append(nan)
                continue
            text = row[pos].strip()
            if number(text):
                parsed.append(float(text))
                continue
            parsed.append(nan)
            if text.lower() not in MISSING_TOKENS:
                bad_rows.append(int(rows[i]))
                bad_vals.append(row[pos])
                reported.add((int(rows[i]), name))
        values = np.array(parsed, dtype=float)
        if bad_rows:
            collector.add(
                table.path, f"{name} is a number (decimal point '.', no units or thousands separators)",
                column=labels.get(name, name), rows=bad_rows, value=_short(bad_vals),
            )
        data[name] = values
    for name in integer_columns:
        if name not in data:
            continue
        v = np.asarray(data[name], dtype=float)
        frac = np.isfinite(v) & (v != np.round(v))
        if frac.any():
            collector.add(
                table.path, f"{name} is a whole number", column=labels.get(name, name),
                rows=rows[frac].tolist(), value=_short(v[frac].tolist()),
            )
            for r in rows[frac]:
                reported.add((int(r), name))
    for name, pos in text_columns.items():
        data[name] = pd.array([row[pos] if pos < len(row) and row[pos] != "" else None for row in table.cells],
                              dtype="str")
    frame = pd.DataFrame(data, index=pd.Index(rows, name="row"))
    for name in integer_columns:
        if name in frame and frame[name].notna().all() and (frame[name] == np.round(frame[name])).all():
            frame[name] = frame[name].astype(np.int64)
    return frame, reported


def with_file_lines(violations: Sequence[Violation], table: CsvTable) -> list[Violation]:
    """Append the file line numbers to violations of ``table`` when comments/blank lines shift them."""
    if not table.lines_shifted:
        return list(violations)
    out = []
    for v in violations:
        if v.file == table.path and v.rows:
            idx = [r - 1 for r in v.rows[:10] if 1 <= r <= table.n_rows]
            lines = ", ".join(str(int(table.lines[i])) for i in idx)
            more = " ..." if len(v.rows) > 10 else ""
            where = f"file line{'s' if len(idx) > 1 else ''} {lines}{more}"
            value = f"{v.value}; {where}" if v.value else where
            v = Violation(file=v.file, rule=v.rule, column=v.column, rows=v.rows, value=value)
        out.append(v)
    return out


def raise_collected(collector: Collector, table: CsvTable | None = None, context: str | None = None) -> None:
    """Raise the collected violations (with file lines added for ``table``), if any."""
    if collector.ok:
        return
    violations = with_file_lines(collector.violations, table) if table is not None else collector.violations
    raise InputError(sort_violations(violations), context=context)


def sort_violations(violations: Sequence[Violation]) -> list[Violation]:
    """Whole-file and whole-column problems first, then by first row (stable otherwise)."""
    return sorted(violations, key=lambda v: (bool(v.rows), v.rows[0] if v.rows else 0))


# ---------------------------------------------------------------------------------------------- headers

_UNIT_RE = re.compile(r"\[([^\]]*)\]\s*$")


def normalise_header(text: str) -> tuple[str, str | None]:
    """Split a header cell into a normalised name and its unit (VECTO CSV.md header rules).

    Identifier brackets ``<...>`` are dropped, the unit in ``[...]`` is split off, whitespace collapsed
    and the name lower-cased.

    >>> normalise_header(" <v> [km/h] "), normalise_header("Input Torque [Nm]")
    (('v', 'km/h'), ('input torque', 'Nm'))
    """
    s = text.strip().lstrip("\ufeff")
    unit = None
    m = _UNIT_RE.search(s)
    if m:
        unit = m.group(1).strip()
        s = s[: m.start()]
    s = s.strip()
    if s.startswith("<") and s.endswith(">"):
        s = s[1:-1]
    return re.sub(r"\s+", " ", s.strip()).lower(), unit


def normalise_unit(unit: str) -> str:
    """Comparable form of a unit text: ``"m/s²"``, ``"m/s^2"`` -> ``"m/s2"``; ``"N·m"`` -> ``"nm"``.

    >>> normalise_unit("m/s²"), normalise_unit("N·m"), normalise_unit("min^-1")
    ('m/s2', 'nm', 'min-1')
    """
    u = unit.strip().lower().replace("²", "2").replace("³", "3").replace("^", "")
    return re.sub(r"[\s·*.]", "", u)


@dataclass
class ColumnMapping:
    """Where each canonical column sits in a file (0-based field position) and how it was found."""

    positions: dict[str, int]
    labels: dict[str, str]
    ignored: list[str]
    unexpected: dict[str, int]
    by_position: bool = False

    def as_meta(self) -> dict:
        return {self.labels[c]: c for c in self.positions}


def map_columns(
    table: CsvTable,
    variable_map: Mapping[str, str],
    required: Sequence[str],
    optional: Sequence[str] = (),
    collector: Collector | None = None,
    units: Mapping[str, Iterable[str]] | None = None,
    positional: Sequence[str] | None = None,
    strict: bool = False,
    display: Mapping[str, str] | None = None,
) -> ColumnMapping:
    """Map the header of ``table`` to canonical column names.

    Parameters
    ----------
    table : CsvTable
        Parsed file.
    variable_map : mapping normalised header name -> canonical column
        One per file format (see :mod:`pipeline.io.vecto`); for canonical CSV the identity on the names.
    required, optional : sequences of canonical names
        Columns that must / may be present.
    collector : Collector
        Receives missing/duplicate-column and unit violations.
    units : mapping canonical -> accepted units (normalised), optional
        A unit written in ``[...]`` must be one of these (units are otherwise documentation only).
    positional : sequence of canonical names, optional
        VECTO fall-back (CSV.md): when *no* required header is recognised, read the columns in this
        order and record a warning.
    strict : bool
        Canonical CSV: unknown columns are returned in ``unexpected`` (for the schema's strict check);
        otherwise (VECTO formats) they are ignored and listed in ``ignored``.
    display : mapping canonical -> header text, optional
        How a missing column is named in the message (e.g. ``"fuel consumption [g/h]"`` for ``.vmap``).
    """
    collector = collector if collector is not None else Collector()
    positions: dict[str, int] = {}
    labels: dict[str, str] = {}
    ignored: list[str] = []
    unexpected: dict[str, int] = {}
    seen: dict[str, int] = {}
    for pos, cell in enumerate(table.header):
        name, unit_text = normalise_header(cell)
        canon = variable_map.get(name)
        if canon is None:
            if cell == "":
                collector.add(table.path, "every header field has a column name", column=f"field {pos + 1}")
            elif strict:
                unexpected[cell] = pos
            else:
                ignored.append(cell)
            continue
        if canon in seen:
            collector.add(
                table.path, "column names unique in the header", column=cell,
                value=f"fields {seen[canon] + 1} and {pos + 1} both map to {canon}",
            )
            continue
        seen[canon] = pos
        positions[canon] = pos
        labels[canon] = cell
        if unit_text is not None and units and canon in units:
            allowed = {normalise_unit(u) for u in units[canon]}
            if normalise_unit(unit_text) not in allowed:
                collector.add(
                    table.path, f"unit of {canon} is [{'] or ['.join(sorted(units[canon]))}]",
                    column=cell, value=f"[{unit_text}]",
                )
    missing = [c for c in required if c not in positions]
    if missing and positional is not None and len(missing) == len(required) \
            and len(table.header) >= len(required):
        order = [c for c in positional if c in (*required, *optional)]
        n = min(len(order), len(table.header))
        positions = {c: i for i, c in enumerate(order[:n])}
        labels = {c: table.header[i] for c, i in positions.items()}
        ignored = [h for i, h in enumerate(table.header) if i >= n]
        table.warnings.append(
            "header not recognised (" + ", ".join(table.header) + "); columns read by position as "
            + ", ".join(positions) + " (VECTO CSV fall-back)"
        )
        return ColumnMapping(positions, labels, ignored, {}, by_position=True)
    display = display or {}
    for c in missing:
        collector.add(
            table.path, "required column present", column=display.get(c, c),
            value="header: " + excerpt(", ".join(table.header), 2 * EXCERPT_CHARS),
        )
    return ColumnMapping(positions, labels, ignored, unexpected)


# ---------------------------------------------------------------------------------------------- finish


@dataclass
class Parsed:
    """A file converted to a numeric frame (index = data rows) plus what was found on the way."""

    frame: pd.DataFrame
    table: CsvTable
    meta: dict
    collector: Collector
    skip: set
    labels: dict


def parse_table(
    path: str | Path,
    variable_map: Mapping[str, str],
    required: Sequence[str],
    optional: Sequence[str] = (),
    source_format: str = "csv",
    units: Mapping[str, Iterable[str]] | None = None,
    positional: Sequence[str] | None = None,
    strict: bool = False,
    display: Mapping[str, str] | None = None,
    integer_columns: Iterable[str] = (),
    text_columns: Iterable[str] = (),
    table: CsvTable | None = None,
) -> Parsed:
    """Read, map and convert one file (whole-file errors raise at once, the rest is collected).

    ``table`` may be given when the caller has already read the file (e.g. to find a cycle's kind).
    """
    shown = [display.get(c, c) if display else c for c in required]
    if table is None:
        table = read_csv_table(path, min_columns=len(required), expected=shown)
    collector = Collector()
    mapping = map_columns(
        table, variable_map, required, optional, collector, units=units, positional=positional,
        strict=strict, display=display,
    )
    text_columns = set(text_columns)
    numeric = {c: p for c, p in mapping.positions.items() if c not in text_columns}
    texts = {c: p for c, p in mapping.positions.items() if c in text_columns}
    texts.update(mapping.unexpected)
    frame, skip = numeric_frame(
        table, numeric, collector, integer_columns=integer_columns, text_columns=texts, labels=mapping.labels
    )
    order = [c for c in (*required, *optional) if c in frame.columns]
    frame = frame[order + [c for c in frame.columns if c not in order]]
    skip |= {(None, c) for c in required if c not in mapping.positions}
    meta = {
        "source_format": source_format,
        **table.meta(),
        "column_mapping": mapping.as_meta(),
        "columns_by_position": mapping.by_position,
        "ignored_columns": list(mapping.ignored),
    }
    return Parsed(frame, table, meta, collector, skip, dict(mapping.labels))


def finish(parsed: Parsed, model, context: str | None = None) -> tuple[pd.DataFrame, dict]:
    """Validate a parsed frame with its pandera model; raise every violation, or return ``(df, meta)``.

    The returned frame has a fresh ``RangeIndex`` and the columns in schema order; ``meta["data_rows"]``
    keeps the file's data row of every frame row, so later stages can name the raw row.
    """
    from pipeline.schemas.tables import validate  # local import: the schemas import pipeline.errors only

    parsed.collector.violations.extend(
        validate(parsed.frame, model, parsed.table.path, skip_cells=parsed.skip, labels=parsed.labels)
    )
    parsed.meta["warnings"] = list(parsed.table.warnings)
    raise_collected(parsed.collector, parsed.table, context=context)
    parsed.meta["data_rows"] = [int(r) for r in parsed.frame.index]
    return parsed.frame.reset_index(drop=True), parsed.meta
