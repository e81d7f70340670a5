# Simulation stage: vehicles simulated in batches (config batch_size), every mission x loading of each
# vehicle, one job per batch: a run takes ~0.1 s, far below a job's start-up cost (Python, numba's loop).
# A batch writes one folder holding a sub-folder per vehicle, so the rule stays generic whatever the
# vehicles' missions.

SIM_CODE = module_files(
    "pipeline.stages.simulate",
    "pipeline.stages.batch",
    "pipeline.fleet",
    *SIM_CODE_MODULES,
)


rule compile_kernel:
    # the numba-compiled loop (~20 s CPU to compile) is built once, into numba's on-disk cache, while the lab
    # stage runs; the simulation jobs depend on it and load the compiled loop instead of each compiling it
    input:
        code=SIM_CODE,
    output:
        f"{RESULTS}/jit/kernel.json",
    log:
        f"{RESULTS}/logs/compile_kernel.log",
    benchmark:
        f"{RESULTS}/benchmarks/compile_kernel.tsv"
    priority: 50
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline compile-kernel --out {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule derive_variant:
    input:
        base=lambda wildcards: vehicle_yaml(VARIANTS[wildcards.variant]["base"]),
        code=module_files("pipeline.stages.variants"),
    output:
        f"{RESULTS}/variants/{{variant}}.yaml",
    log:
        f"{RESULTS}/logs/derive_variant/{{variant}}.log",
    conda:
        "../envs/pipeline.yaml"
    params:
        overrides=lambda wildcards: json.dumps(
            VARIANTS[wildcards.variant]["overrides"], sort_keys=True
        ),
    shell:
        "python -m pipeline derive-variant --base {input.base:q} --name {wildcards.variant} "
        "--overrides {params.overrides:q} --out {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"


rule simulate_batch:
    # a batch of vehicles (config batch_size) in one job: vehicle files and variants (batch-NNN) or the
    # vehicles of a fleet (fleet-<fleet>-NNN); one folder <vehicle>/ per vehicle with its summary (and modal files)
    input:
        unpack(batch_inputs),
        code=SIM_CODE,
        kernel=rules.compile_kernel.output[0],
    output:
        directory(f"{RESULTS}/simulation/{{batch}}"),
    log:
        f"{RESULTS}/logs/simulate_batch/{{batch}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/simulate_batch/{{batch}}.tsv"
    wildcard_constraints:
        batch=BATCH_RE,
    conda:
        "../envs/pipeline.yaml"
    params:
        args=batch_args,
    shell:
        "python -m pipeline simulate-batch {params.args} --out {output:q} 2> {log:q} "
        "|| (cat {log:q} >&2; exit 1)"
