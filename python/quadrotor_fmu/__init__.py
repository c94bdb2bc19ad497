"""Python tools around the quadrotor-fmu FMUs (target/fmu/*.fmu).

Modules:
    montecarlo  Monte Carlo robustness study of QuadrotorClosedLoop.fmu over sampled true-plant
                parameters, serially or on dask.distributed
                (``PYTHONPATH=python python -m quadrotor_fmu.montecarlo --help``).
    plots       the study's figures: PNG through matplotlib when it is installed, else SVG
                written by hand (no dependency).

See python/README.md.
"""

__version__ = "0.1.0"
