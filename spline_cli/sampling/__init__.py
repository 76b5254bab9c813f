"""Sampling a curve: the S*N+1 rule, equal arc-length steps, adaptive tolerance."""
