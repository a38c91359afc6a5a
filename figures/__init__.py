"""One module per paper figure (`figNN.py`), each a thin script: it declares its scenes, calls the solvers of
`reproduction`, plots like the paper and writes `figures/out/figNN.{pdf,png,csv}` (see `figures.output`)."""
