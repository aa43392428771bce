"""The application layer: the command lines (``cli``, ``flags``,
``sweep_cli``), what a run writes (``outputs``, ``plotting``,
``run_folder``), sweeps (``sweep``, ``sweep_jobs``), the progress bar and
the laws' comparison (``compare``). Nothing below imports it."""
