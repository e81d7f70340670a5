"""hdv-co2-pipeline: heavy-duty vehicle CO2 certification, from lab measurements to declaration."""


def __getattr__(name: str):
    """``__version__``, looked up in the installed distribution's metadata on first use (not at import: the
    workflow's thin job clients, :mod:`pipeline.__main__`, never need it)."""
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            value = version("hdv-co2-pipeline")
        except PackageNotFoundError:  # pragma: no cover - running from a source tree without install
            value = "0.0.0+unknown"
        globals()["__version__"] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
