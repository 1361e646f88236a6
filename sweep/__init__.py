"""Sweeps: many runs of scenarios -- seeds, settings, baselines -- as Dask tasks.

``astrobaby sweep SWEEP.yaml`` (:mod:`astrobaby.sweep.commands`) reads a sweep file
(:mod:`~astrobaby.sweep.spec`), runs each run as one task in a worker process
(:mod:`~astrobaby.sweep.execute`, :mod:`~astrobaby.sweep.task`), and writes ``sweep.csv``
(:mod:`~astrobaby.sweep.tables`), ``summary.csv`` (:mod:`~astrobaby.sweep.statistics`) and the
figures (:mod:`~astrobaby.sweep.figures`).
"""
