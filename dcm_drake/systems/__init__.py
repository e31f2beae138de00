"""Thin Drake ``LeafSystem`` wrappers around the pure method in :mod:`dcm_drake.method`."""
