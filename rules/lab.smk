# Lab stage: raw component measurements -> validated, fitted Parquet artifacts.

INGEST_CODE = module_files(
    "pipeline.stages.ingest",
    "pipeline.io.readers",
    "pipeline.io.vecto",
    "pipeline.io.csvio",
    "pipeline.schemas.tables",
    "pipeline.models.full_load",
    "pipeline.models.whtc",
)


rule ingest_fuel_map:
    input:
        raw=fuel_map_source,
        code=INGEST_CODE,
    output:
        f"{RESULTS}/engines/{{engine}}/fuel_map_points.parquet",
    log:
        f"{RESULTS}/logs/ingest_fuel_map/{{engine}}.log",
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline ingest --rule ingest_fuel_map --kind fuel_map --input {input.raw:q} "
        "--output {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule ingest_full_load:
    input:
        raw=full_load_source,
        engine_yaml=f"{INPUTS}/engines/{{engine}}/engine.yaml",
        code=INGEST_CODE,
    output:
        f"{RESULTS}/engines/{{engine}}/full_load.parquet",
    log:
        f"{RESULTS}/logs/ingest_full_load/{{engine}}.log",
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline ingest --rule ingest_full_load --kind full_load --input {input.raw:q} "
        "--engine-yaml {input.engine_yaml:q} --output {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule ingest_whtc_trace:
    input:
        raw=f"{INPUTS}/engines/{{engine}}/whtc.csv",
        code=INGEST_CODE,
    output:
        f"{RESULTS}/engines/{{engine}}/whtc_trace.parquet",
    log:
        f"{RESULTS}/logs/ingest_whtc_trace/{{engine}}.log",
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline ingest --rule ingest_whtc_trace --kind whtc_trace --input {input.raw:q} "
        "--output {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule ingest_whtc_measured:
    input:
        raw=f"{INPUTS}/engines/{{engine}}/whtc_measured.csv",
        code=INGEST_CODE,
    output:
        f"{RESULTS}/engines/{{engine}}/whtc_measured.parquet",
    log:
        f"{RESULTS}/logs/ingest_whtc_measured/{{engine}}.log",
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline ingest --rule ingest_whtc_measured --kind whtc_measured --input {input.raw:q} "
        "--output {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule ingest_exhaust_map:
    input:
        raw=f"{INPUTS}/engines/{{engine}}/exhaust_map.csv",
        code=INGEST_CODE,
    output:
        f"{RESULTS}/engines/{{engine}}/exhaust_map.parquet",
    log:
        f"{RESULTS}/logs/ingest_exhaust_map/{{engine}}.log",
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline ingest --rule ingest_exhaust_map --kind exhaust_map --input {input.raw:q} "
        "--output {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule fit_fuel_map:
    input:
        points=f"{RESULTS}/engines/{{engine}}/fuel_map_points.parquet",
        full_load=f"{RESULTS}/engines/{{engine}}/full_load.parquet",
        code=module_files(
            "pipeline.stages.lab",
            "pipeline.models.fuel_map",
            "pipeline.models.full_load",
        ),
    output:
        fuel_map=f"{RESULTS}/engines/{{engine}}/fuel_map.parquet",
        grid=f"{RESULTS}/engines/{{engine}}/fuel_map_grid.parquet",
    log:
        f"{RESULTS}/logs/fit_fuel_map/{{engine}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/fit_fuel_map/{{engine}}.tsv"
    conda:
        "../envs/pipeline.yaml"
    params:
        extrapolation=config["fuel_map_extrapolation"],
    shell:
        "python -m pipeline fit-fuel-map --points {input.points:q} --full-load {input.full_load:q} "
        "--extrapolation {params.extrapolation} --out {output.fuel_map:q} --grid-out {output.grid:q} "
        "2> {log:q} || (cat {log:q} >&2; exit 1)"


rule write_whtc_weights:
    input:
        code=module_files("pipeline.stages.weights", "pipeline.models.whtc"),
    output:
        f"{RESULTS}/config/whtc_weights.json",
    log:
        f"{RESULTS}/logs/write_whtc_weights.log",
    conda:
        "../envs/pipeline.yaml"
    params:
        weights=json.dumps(config.get("whtc_weights", {}), sort_keys=True),
    shell:
        "python -m pipeline whtc-weights --overrides {params.weights:q} --out {output:q} 2> {log:q} "
        "|| (cat {log:q} >&2; exit 1)"


rule compute_whtc_correction:
    input:
        trace=f"{RESULTS}/engines/{{engine}}/whtc_trace.parquet",
        measured=f"{RESULTS}/engines/{{engine}}/whtc_measured.parquet",
        fuel_map=f"{RESULTS}/engines/{{engine}}/fuel_map.parquet",
        full_load=f"{RESULTS}/engines/{{engine}}/full_load.parquet",
        weights=f"{RESULTS}/config/whtc_weights.json",
        code=module_files(
            "pipeline.stages.lab",
            "pipeline.models.whtc",
            "pipeline.models.fuel_map",
            "pipeline.models.full_load",
        ),
    output:
        correction=f"{RESULTS}/engines/{{engine}}/whtc_correction.parquet",
        by_mission=f"{RESULTS}/engines/{{engine}}/whtc_by_mission.parquet",
    log:
        f"{RESULTS}/logs/compute_whtc_correction/{{engine}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/compute_whtc_correction/{{engine}}.tsv"
    conda:
        "../envs/pipeline.yaml"
    params:
        cf_band=" ".join(str(v) for v in config["whtc_correction_factor_band"]),
    shell:
        "python -m pipeline whtc-correction --trace {input.trace:q} --measured {input.measured:q} "
        "--fuel-map {input.fuel_map:q} --full-load {input.full_load:q} --weights {input.weights:q} "
        "--correction-factor-band {params.cf_band} "
        "--out {output.correction:q} --by-mission-out {output.by_mission:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule declared_whtc_correction:
    # engines without a WHTC measurement (e.g. imported VECTO engineering jobs): factors from engine.yaml
    input:
        full_load=f"{RESULTS}/engines/{{engine}}/full_load.parquet",
        weights=f"{RESULTS}/config/whtc_weights.json",
        code=module_files("pipeline.stages.weights", "pipeline.models.whtc"),
    output:
        by_mission=f"{RESULTS}/engines/{{engine}}/whtc_by_mission.parquet",
    log:
        f"{RESULTS}/logs/declared_whtc_correction/{{engine}}.log",
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline whtc-declared --full-load {input.full_load:q} "
        "--weights {input.weights:q} --by-mission-out {output.by_mission:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


ruleorder: compute_whtc_correction > declared_whtc_correction


rule ingest_iso8854_points:
    input:
        raw=f"{INPUTS}/alternators/{{alternator}}/iso8854_points.csv",
        code=INGEST_CODE,
    output:
        f"{RESULTS}/alternators/{{alternator}}/iso8854_points.parquet",
    log:
        f"{RESULTS}/logs/ingest_iso8854_points/{{alternator}}.log",
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline ingest --rule ingest_iso8854_points --kind iso8854_points --input {input.raw:q} "
        "--output {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule fit_alternator_map:
    input:
        points=f"{RESULTS}/alternators/{{alternator}}/iso8854_points.parquet",
        code=module_files("pipeline.stages.lab", "pipeline.models.alternator"),
    output:
        f"{RESULTS}/alternators/{{alternator}}/alternator_map.parquet",
    log:
        f"{RESULTS}/logs/fit_alternator_map/{{alternator}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/fit_alternator_map/{{alternator}}.tsv"
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline fit-alternator-map --points {input.points:q} --out {output:q} "
        "2> {log:q} || (cat {log:q} >&2; exit 1)"


rule ingest_burner_bench:
    input:
        raw=f"{INPUTS}/whr/{{whr}}/burner_bench.csv",
        code=INGEST_CODE,
    output:
        f"{RESULTS}/whr/{{whr}}/burner_bench.parquet",
    log:
        f"{RESULTS}/logs/ingest_burner_bench/{{whr}}.log",
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline ingest --rule ingest_burner_bench --kind burner_bench --input {input.raw:q} "
        "--output {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule fit_whr_map:
    input:
        bench=f"{RESULTS}/whr/{{whr}}/burner_bench.parquet",
        exhaust_map=whr_exhaust_map,
        spec=whr_yaml,
        code=module_files(
            "pipeline.stages.lab", "pipeline.models.whr", "pipeline.models.thermo"
        ),
    output:
        f"{RESULTS}/whr/{{whr}}/whr_map.parquet",
    log:
        f"{RESULTS}/logs/fit_whr_map/{{whr}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/fit_whr_map/{{whr}}.tsv"
    conda:
        "../envs/pipeline.yaml"
    params:
        sink=whr_sink_temperature,
        exhaust=lambda wildcards, input: (
            f"--exhaust-map {input.exhaust_map}" if input.exhaust_map else ""
        ),
    shell:
        "python -m pipeline fit-whr-map --bench {input.bench:q} {params.exhaust} --sink-temperature-c {params.sink} "
        "--out {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule ingest_loss_tests:
    input:
        raw=loss_test_sources,
        gearbox_yaml=f"{INPUTS}/gearboxes/{{gearbox}}/gearbox.yaml",
        code=INGEST_CODE,
    output:
        f"{RESULTS}/gearboxes/{{gearbox}}/loss_tests.parquet",
    log:
        f"{RESULTS}/logs/ingest_loss_tests/{{gearbox}}.log",
    conda:
        "../envs/pipeline.yaml"
    params:
        folder=lambda wildcards, input: os.path.dirname(input.gearbox_yaml),
    shell:
        "python -m pipeline ingest --rule ingest_loss_tests --kind loss_tests --input {params.folder:q} "
        "--gearbox-yaml {input.gearbox_yaml:q} --output {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule fit_loss_map:
    input:
        tests=f"{RESULTS}/gearboxes/{{gearbox}}/loss_tests.parquet",
        code=module_files("pipeline.stages.lab", "pipeline.models.gearbox_loss"),
    output:
        f"{RESULTS}/gearboxes/{{gearbox}}/loss_map.parquet",
    log:
        f"{RESULTS}/logs/fit_loss_map/{{gearbox}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/fit_loss_map/{{gearbox}}.tsv"
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline fit-loss-map --tests {input.tests:q} --out {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule ingest_cycle:
    input:
        raw=f"{INPUTS}/cycles/{{cycle}}.vdri",
        code=INGEST_CODE,
    output:
        f"{RESULTS}/cycles/{{cycle}}.parquet",
    log:
        f"{RESULTS}/logs/ingest_cycle/{{cycle}}.log",
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline ingest --rule ingest_cycle --kind cycle --input {input.raw:q} "
        "--output {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"
