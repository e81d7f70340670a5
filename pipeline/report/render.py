"""Jinja2 rendering of the HTML reports (autoescape on; SVG plots marked safe explicitly).

Filters used by the templates:

``fmt(value, digits)``
    Fixed-point text with ``digits`` decimals; ``–`` for missing or non-finite values.
``rawnum(value)``
    The exact value for the ``data-value`` attribute: ``repr`` of the float (shortest text that reads
    back to the same double), ``nan``/``inf`` as Python prints them, empty for ``None``.  Tests compare
    these attributes with the Parquet summary.
"""
from __future__ import annotations

import functools

import math
from dataclasses import dataclass, field
from typing import Any

import jinja2
from markupsafe import Markup


def fmt(value: Any, digits: int = 2) -> str:
    """Rounded display text of a number (``–`` when missing)."""
    if value is None:
        return "–"
    try:
        x = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(x):
        return "–"
    text = f"{x:.{int(digits)}f}"
    return "0" + text[2:] if text.startswith("-0") and float(text) == 0 else text


def rawnum(value: Any) -> str:
    """Exact text of a number for ``data-value`` (see module docstring)."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    try:
        return repr(float(value))
    except (TypeError, ValueError):
        return str(value)


@dataclass
class Figure:
    """One plot of a report: stable ``id``, ``kind``, caption, SVG text and ``data-*`` attributes."""

    id: str
    kind: str
    caption: str
    svg: Markup
    data: dict[str, str] = field(default_factory=dict)


@functools.lru_cache(maxsize=None)
def environment() -> jinja2.Environment:
    """The reports' Jinja2 environment (templates of ``pipeline/report/templates``, autoescape on; one per
    process, so a template is compiled once - Jinja2 recompiles a template whose file changed)."""
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("pipeline.report", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=False,
        lstrip_blocks=False,
        keep_trailing_newline=True,
    )
    env.filters["fmt"] = fmt
    env.filters["rawnum"] = rawnum
    return env


def render(template: str, **context: Any) -> str:
    """Render a template of the package with ``context``."""
    return environment().get_template(template).render(**context)
