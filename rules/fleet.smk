# Fleets (inputs/fleets/<id>.yaml): the simulation batches' summaries of a fleet's vehicles collected into
# one Parquet dataset partitioned by vehicle, and the fleet report.

FLEET_CODE = module_files("pipeline.stages.fleet_results")


rule fleet_dataset:
    input:
        fleet=lambda wildcards: str(fleets.fleet_path(INPUTS, wildcards.fleet)),
        batches=lambda wildcards: fleet_batch_dirs(wildcards.fleet),
        code=FLEET_CODE,
    output:
        dataset=directory(f"{RESULTS}/fleet/{{fleet}}/summary"),
        vehicles=f"{RESULTS}/fleet/{{fleet}}/vehicles.parquet",
    log:
        f"{RESULTS}/logs/fleet_dataset/{{fleet}}.log",
    wildcard_constraints:
        fleet=FLEET_RE,
    conda:
        "../envs/pipeline.yaml"
    params:
        batches=lambda wildcards, input: " ".join(
            f"--batch {shlex.quote(b)}" for b in input.batches
        ),
        inputs_root=INPUTS,
    shell:
        "python -m pipeline fleet-dataset --fleet {input.fleet:q} --inputs-root {params.inputs_root:q} "
        "{params.batches} --out {output.dataset:q} --vehicles-out {output.vehicles:q} 2> {log:q} "
        "|| (cat {log:q} >&2; exit 1)"


rule fleet_report:
    input:
        fleet=lambda wildcards: str(fleets.fleet_path(INPUTS, wildcards.fleet)),
        dataset=f"{RESULTS}/fleet/{{fleet}}/summary",
        vehicles=f"{RESULTS}/fleet/{{fleet}}/vehicles.parquet",
        code=FLEET_CODE + REPORT_CODE,
    output:
        effects=f"{RESULTS}/fleet/{{fleet}}/effects.parquet",
        html=report(
            f"{RESULTS}/reports/fleets/{{fleet}}.html",
            caption="../pipeline/report/captions/fleet.rst",
            category="Fleets",
            labels={"fleet": "{fleet}"},
        ),
        plots=report(
            directory(f"{RESULTS}/reports/plots/fleets/{{fleet}}"),
            patterns=["{name}.svg"],
            caption="../pipeline/report/captions/fleet_plot.rst",
            category="Fleets",
            subcategory="{fleet}",
            labels={"fleet": "{fleet}", "figure": "{name}"},
        ),
    log:
        f"{RESULTS}/logs/fleet_report/{{fleet}}.log",
    wildcard_constraints:
        fleet=FLEET_RE,
    conda:
        "../envs/pipeline.yaml"
    params:
        inputs_root=INPUTS,
    shell:
        "python -m pipeline fleet-report --fleet {input.fleet:q} --inputs-root {params.inputs_root:q} "
        "--dataset {input.dataset:q} --vehicles {input.vehicles:q} --effects-out {output.effects:q} "
        "--out {output.html:q} --plots-dir {output.plots:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"
