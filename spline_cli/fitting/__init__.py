"""Fitting: from dense or noisy points to a few smooth pieces (``spline-cli fit``, issue 14)."""
