# hdv-co2-pipeline: raw lab measurements -> component artifacts -> mission simulation -> declaration.
# Rules are thin: each is a `shell:` call of `python -m pipeline <subcommand>` (see pipeline/cli.py).
import os

from snakemake.utils import min_version, validate

from pipeline.provenance import INPUTS_ROOT_ENV, RESULTS_ROOT_ENV
from pipeline.worker import ENV as WORKER_ENV
from pipeline.workflow import config_size_error

min_version("8.0")


configfile: "config/config.yaml"


# a YAML alias bomb in a config file is refused before anything walks the config
if config_size_error(config):
    raise WorkflowError(config_size_error(config))
validate(config, "schemas/config.schema.yaml")


include: "rules/common.smk"


# The study's roots, named once for every job (a job run elsewhere re-reads this file): artifacts record
# their input and output paths relative to them (inputs:..., results:...; pipeline.provenance), so the
# same study run in another folder or on another machine writes byte-identical artifacts.
os.environ.update({INPUTS_ROOT_ENV: INPUTS, RESULTS_ROOT_ENV: RESULTS})
# the jobs' `python -m pipeline` runs in a fork server's child when the worker is on (pipeline.worker)
if config["worker"] in (True, "true", "on"):
    os.environ[WORKER_ENV] = "1"
else:
    os.environ.pop(WORKER_ENV, None)


include: "rules/lab.smk"
include: "rules/simulate.smk"
include: "rules/report.smk"
include: "rules/declaration.smk"
include: "rules/fleet.smk"


rule all:
    default_target: True
    input:
        all_targets(),


# one run at a time per results folder: a lock held by this Snakemake process, released when it ends
onstart:
    lock_results()


onsuccess:
    unlock_results()


onerror:
    unlock_results()
