"""``python -m pipeline <subcommand>``; with the workflow's worker enabled, run by a fork server
(:mod:`pipeline.worker`) when one is up, else in this process."""
import os
import sys

if __name__ == "__main__":
    if os.environ.get("HDV_CO2_WORKER") == "1":
        from .worker import enabled, run

        if enabled():
            code = run(sys.argv[1:])
            if code is not None:
                raise SystemExit(code)
    from .cli import main

    raise SystemExit(main())
