"""Validation study (`make validate`): error against run time for the analytic and experimental
references (weldsph.validation.references) at several spacings and time steps, and the
stability matrix of stiff and extreme cases. `python -m weldsph.validation --help`."""
