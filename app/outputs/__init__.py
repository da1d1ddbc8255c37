"""The outputs wing: trajectory files, every matplotlib figure, the report, the bench, the paper's numbers."""
