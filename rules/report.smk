# Declaration and report stage.

REPORT_CODE = module_files("pipeline.stages.report")


rule write_declaration_weights:
    input:
        code=module_files("pipeline.stages.weights"),
    output:
        f"{RESULTS}/config/declaration_weights/{{vehicle}}.json",
    log:
        f"{RESULTS}/logs/write_declaration_weights/{{vehicle}}.log",
    conda:
        "../envs/pipeline.yaml"
    params:
        weights=lambda wildcards: json.dumps(
            config.get("declaration_weights", {}).get(wildcards.vehicle, []),
            sort_keys=True,
        ),
    shell:
        "python -m pipeline declaration-weights --weights {params.weights:q} --out {output:q} 2> {log:q} "
        "|| (cat {log:q} >&2; exit 1)"


rule declare_and_report:
    # the declaration record and its audit report in one job: the report renders the declaration just
    # written, and one process pays Python's and matplotlib's start-up once for both
    input:
        unpack(declare_inputs),
        code=module_files(
            "pipeline.stages.declare",
            "pipeline.declaration.expand",
            "pipeline.stages.report",
        ),
    output:
        declaration=f"{RESULTS}/declarations/{{vehicle}}.json",
        html=report(
            f"{RESULTS}/reports/{{vehicle}}.html",
            caption="../pipeline/report/captions/audit_report.rst",
            category="Audit reports",
            labels={"vehicle": "{vehicle}"},
        ),
        plots=report(
            directory(f"{RESULTS}/reports/plots/{{vehicle}}"),
            patterns=["{name}.svg"],
            caption="../pipeline/report/captions/key_plots.rst",
            category="Key plots",
            subcategory="{vehicle}",
            labels={"vehicle": "{vehicle}", "figure": "{name}"},
        ),
    log:
        f"{RESULTS}/logs/declare_and_report/{{vehicle}}.log",
    wildcard_constraints:
        vehicle=VEHICLE_RE,
    conda:
        "../envs/pipeline.yaml"
    params:
        args=report_args,
    shell:
        "python -m pipeline report --declaration-out {output.declaration:q} --vehicle {input.vehicle:q} "
        "--whtc-by-mission {input.whtc_by_mission:q} {params.args} --out {output.html:q} "
        "--plots-dir {output.plots:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule compare_variants:
    input:
        simulations=lambda wildcards: sorted({simulation_dir(v) for v in VEHICLES}),
        declarations=lambda wildcards: list(compare_declarations().values()),
        code=REPORT_CODE,
    output:
        parquet=f"{RESULTS}/comparison.parquet",
        html=report(
            f"{RESULTS}/reports/comparison.html",
            caption="../pipeline/report/captions/comparison.rst",
            category="Technology comparison",
        ),
        plots=report(
            directory(f"{RESULTS}/reports/plots/comparison"),
            patterns=["{name}.svg"],
            caption="../pipeline/report/captions/comparison_plot.rst",
            category="Technology comparison",
            labels={"figure": "{name}"},
        ),
    log:
        f"{RESULTS}/logs/compare_variants.log",
    conda:
        "../envs/pipeline.yaml"
    params:
        args=compare_args,
    shell:
        "python -m pipeline compare {params.args} --out-parquet {output.parquet:q} --out-html {output.html:q} "
        "--plots-dir {output.plots:q} "
        "2> {log:q} || (cat {log:q} >&2; exit 1)"
