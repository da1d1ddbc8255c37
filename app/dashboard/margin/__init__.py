"""The dashboard's live delay margin: what a margin depends on (``job``), the service keeping at most
one search running (``service``), the child process's body (``worker``), its label and the delay
slider's mark (``view``), and the ``--margin-map`` folder (``map``) with its heatmap (``map_view``).
docs/architecture.md#dashboard-threads says how they run."""
