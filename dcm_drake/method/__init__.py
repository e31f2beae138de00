"""The paper's method in pure numpy (no Drake): interpolation, preview, transitions, walking plans."""
