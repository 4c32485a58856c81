"""The explicit product engine (numpy): the baseline."""
