"""Studies built on the solvers: many curves and what is derived from them.

pressure.py  the curve at several bag pressures, and rigid bags
design.py    the least bag pressure whose curve meets a required righting moment
comparison.py the rigid-bag drainage curve of a run (--compare rigid)

axes.py          the values of a study file's [axes], [[case]] and [overlay] tables
                 (docs/studies.md)
cases.py         a study's cases: what a case is, its id, and what its parameters do to
                 the problem
cluster.py       the engine's dask.distributed client, the machine's worker cap, the
                 scheduler address's check
failures.py      the failure study: the intact curve and each single-bag (and pair)
                 failure, on the study engine
grid.py          the study engine: every case of a study solved on dask.distributed,
                 written below DIR
grid_summary.py  the study engine's summary files and overlay figure
                 (eqsolve.studies.grid writes them)
limiting_cg.py   the limiting CG (the max-VCG curve): the highest CG at which every
                 criterion passes
limiting_cg_files.py  its files: summary.csv, summary.json, limiting_cg.png, solves.csv
quiet_worker.py  preloaded into each worker process of the study engine's LocalCluster
                 (dask's `preload`): dask.distributed's log lines and every Python
                 warning off in that process
strings.py       the small readers of a study file: its key checks and its strings
                 (eqsolve.tables)
study_file.py    read a study file (docs/studies.md) into a Study: the problem, the
                 method, the heels, the cases
wave.py          the wave study: the curve at N crest positions over one wave length and
                 in calm water
"""
