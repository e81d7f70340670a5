# Workflow profile Snakemake loads by default (profiles/default beside the Snakefile); command-line options
# and --profile override it.
#
# greedy job selection: the default "ilp" scheduler solves an integer program (PuLP's CBC solver, a
# subprocess) every time jobs finish while more are ready than cores are free; on this workflow's many short
# lab jobs that costs more than it saves, and greedy selection already runs the simulation path first
# (rule priorities).
scheduler: greedy
