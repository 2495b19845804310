#!/usr/bin/env python3
"""Serve one BBOB noiseless problem (COCO, Hansen et al. 2009) over railopt's black-box line protocol.

Usage: python3 scripts/bbob_serve.py FUNCTION DIM INSTANCE
Reads one point per line (numbers separated by blanks or commas) and answers one value per line.
"""
import sys


def bbob_problem(function, dimension, instance):
    import cocoex
    suite = cocoex.Suite("bbob", f"instances: {instance}", f"function_indices: {function} dimensions: {dimension}")
    return suite.get_problem_by_function_dimension_instance(function, dimension, instance)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    problem = bbob_problem(int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]))
    for line in sys.stdin:
        line = line.strip()
        if not line:
            continue
        x = [float(v) for v in line.replace(",", " ").split()]
        sys.stdout.write(repr(float(problem(x))) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
