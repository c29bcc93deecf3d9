"""Benchmarks of transcend_lab, run by ``make bench`` (``python -m bench``)."""
