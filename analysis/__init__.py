"""Analysis of results: learning curves, control theory, reports (reads results files, never running objects)."""
