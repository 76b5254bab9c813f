"""What every layer shares and that needs no numpy: errors, names, defaults,
the curve-type registry."""
