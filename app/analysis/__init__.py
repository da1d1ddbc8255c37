"""The analysis wing: metrics of a run, its JSON summary, experiments made of runs."""
