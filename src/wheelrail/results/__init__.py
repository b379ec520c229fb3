"""Results: labelled xarray Datasets, their summary, force spectra and plots."""

__all__: list[str] = []
