#!/usr/bin/python3
"""The coefficients of lib/core/include/quadsim/core/arcsine.hpp.

asin x = x + x z P(z) with z = x^2 on |x| <= 1/2; P is the degree-12 polynomial
that interpolates g(z) = (asin sqrt(z) - sqrt(z)) / z^(3/2) at the 13 Chebyshev
nodes of [0, 1/4], solved in 60-digit arithmetic (Debian's python3-mpmath, which
setup.sh does not install: this is a one-off tool, not part of the build) and
rounded to double. Prints each c_k as a C++ hexadecimal literal, then the
interpolant's largest error against g on a fine grid.

    /usr/bin/python3 scripts/fit_arcsine.py
"""
import mpmath as mp

mp.mp.dps = 60
DEGREE = 12
UPPER = mp.mpf(1) / 4  # z = x^2 for |x| <= 1/2


def g(z):
    if z == 0:
        return mp.mpf(1) / 6
    root = mp.sqrt(z)
    return (mp.asin(root) - root) / (z * root)


def main():
    n = DEGREE + 1
    nodes = [UPPER / 2 * (1 + mp.cos(mp.pi * (k + mp.mpf(1) / 2) / n)) for k in range(n)]
    vandermonde = mp.matrix([[z ** j for j in range(n)] for z in nodes])
    coefficients = mp.lu_solve(vandermonde, mp.matrix([g(z) for z in nodes]))
    for k in range(n):
        print(f"c{k} = {float(coefficients[k]).hex()}")
    grid = [UPPER * i / 2000 for i in range(1, 2001)]
    worst = max(abs(sum(coefficients[j] * z ** j for j in range(n)) - g(z)) for z in grid)
    print(f"largest |P - g| on [0, 1/4]: {mp.nstr(worst, 3)}")


if __name__ == "__main__":
    main()
