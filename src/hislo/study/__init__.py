"""Studies: parameter spaces, sweeps on serial / processes / dask executors, optimisation.

- :mod:`hislo.study.spaces`: grid, Latin hypercube, CSV of cases, Monte Carlo;
- :mod:`hislo.study.executors`: ``serial``, ``processes``, ``dask`` (dask.distributed);
- :mod:`hislo.study.sweep`: one tidy row per case, checkpoint and resume;
- :mod:`hislo.study.optimise`: the loading plan that minimises A(8) or VDV(8) under the
  door-clearance constraint and a cycle-time budget, with its Pareto front.

Nothing heavy is imported here; import the submodules.
"""
