"""Reliability under bad input, faults and hostile files (fuzzed tasks, killed runs, edge poses)."""
