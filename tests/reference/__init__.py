"""Independent reference implementations the tests and benches compare goalassist with."""
