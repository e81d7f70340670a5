# Declaration mode: the mission cycles the method fixes, ingested from the package data (the tables'
# version folder or pipeline/data/cycles/), one artifact per cycle id decl-<version>-<cycle>.

DECLARATION_CYCLES = declaration_cycles()


rule ingest_declaration_cycle:
    input:
        raw=lambda wildcards: DECLARATION_CYCLES[wildcards.cycle],
        code=INGEST_CODE,
    output:
        f"{RESULTS}/declaration/cycles/{{cycle}}.parquet",
    log:
        f"{RESULTS}/logs/ingest_declaration_cycle/{{cycle}}.log",
    wildcard_constraints:
        cycle="|".join(re.escape(c) for c in DECLARATION_CYCLES) or "(?!)",
    conda:
        "../envs/pipeline.yaml"
    shell:
        "python -m pipeline ingest --rule ingest_declaration_cycle --kind cycle --input {input.raw:q} "
        "--output {output:q} 2> {log:q} || (cat {log:q} >&2; exit 1)"
