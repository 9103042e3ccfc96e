"""The pkm command-line tools: run, compare, bench, report, replay, regress, path."""
