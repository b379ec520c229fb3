"""The paper's figures: data from the public API, drawn by wheelrail.results.dataset.plotting."""

__all__: list[str] = []
