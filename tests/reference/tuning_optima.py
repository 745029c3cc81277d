#!/usr/bin/env python3
"""Independent reference optima for the PID tuner's tests.

What it computes
----------------
Constrained optimal PID tunings for a few textbook problems (A, B, C1..C6,
defined in PROBLEMS below; C6 tunes N as well), computed from first principles with numpy/scipy
only, independently of the C++ implementation.  Output: JSON (stdout, or the
path given as argv[1]) with, per problem, the optimum x*, the cost J*, the
constraint values at x* (Ms, Mt, Mks), which bounds/constraints are active,
the number of starts and how many finished within 0.1 % of the best cost.

Controller (discrete, sample time h = Ts, all states start at 0)
  filter order 0: yf = y
  filter order 1: backward Euler of 1/(Tf s+1): yf = f0 y + f1 yf[-1]
  filter order 2: backward Euler of 1/((Tf s)^2+sqrt2 Tf s+1):
                  yf = f0 y + f1 yf[-1] + f2 yf[-2]
  bi = Kp h/Ti; order 0: ad = Td/(Td+N h), bd = Kp N ad; order 1/2: ad = 0,
  bd = Kp Td/h.
  P = Kp (b r - yf); D = ad D - bd (yf - yf[-1]); u = P + I + D;
  I += bi (r - yf).
  Continuous counterpart (frequency-domain constraints):
  order 0: C(s) = Kp (1 + 1/(Ti s) + Td s/(1 + Td s/N));
  order 1/2: C(s) = Kp (1 + 1/(Ti s) + Td s) F(s).

Plant: exact zero-order-hold discretisation of G(s) e^{-theta s} with a
fractional delay: theta = d h + tau, 0 <= tau < h, so that
  x[k+1] = Phi x[k] + Gamma0 w[k-d] + Gamma1 w[k-d-1],  y[k] = C x[k],
  Phi = e^{Ah}, Gamma0 = int_0^{h-tau} e^{As} ds B,
  Gamma1 = e^{A(h-tau)} int_0^{tau} e^{As} ds B
(integrals from expm of the augmented matrix [[A, B], [0, 0]]).  w = u + d,
d the load disturbance (a unit step at the plant input for the load costs).

Costs (n = round(horizon/Ts), left-rectangle sums over k = 0..n-1):
  setpoint-ise/-iae: r = 1, d = 0, e = r - y, J = Ts sum e^2 or Ts sum |e|
  load-ise/-iae:     r = 0, d = 1, e = -y
  load-ie:           J = Ti/Kp (b fixed to 1)
  The sampled responses are computed with scipy.signal.lfilter on the closed
  loop's transfer functions in z^-1 (polynomial algebra of the plant's ZOH
  transfer function, the filter and the PID); the self-checks compare this
  with a literal per-sample loop and the ZOH with the continuous step
  response (for a step input the sampled output equals y_c(t_k - theta)).

Constraints (continuous loop L = C G e^{-theta s}, exact delay):
  * closed-loop stability by the Nyquist criterion: the winding of 1+L(jw)
    is accumulated on a log grid (w_lo .. w_hi, 250 points/decade, spanning
    1e-3 x the slowest to 1e3 x the fastest feature of the loop; intervals
    where |L| > 0.3 are subdivided so that the delay's phase advances at most
    0.2 rad per step); the integrator at s = 0 is indented to the right, so
    Z = P - (2 Delta_(0+..inf) arg(1+L) - pi)/(2 pi), P = RHP plant poles.
  * Ms = sup|1/(1+L)|, Mt = sup|L/(1+L)|, Mks = sup|C/(1+L)| on the same
    grid; every grid local maximum within 5 % of the largest (at most 4) is
    refined by bounded Brent (scipy minimize_scalar, xatol 1e-10 in ln w),
    which makes the peaks accurate to far better than 1e-6 relative.
    Constraints are used as 1 - M/M_max >= 0.

Optimisation: variables in ln space, box (ln(1e-4 ub), ln ub) (b: (ln 1e-2,
0)); 4096 scrambled-Sobol points (fixed seed) are screened for stability and
constraint violation; N_STARTS starts are taken from the feasible ones (half
the best by cost, half at random), topped up with the least-violating stable
points; each runs SLSQP (numerical gradients, ftol 1e-12 on the cost
normalised by its value at the start, maxiter 400).  A finish counts as
feasible if stable and every peak <= limit (1 + 1e-6).  The best feasible
finish is polished once more with SLSQP and re-verified on a 4x denser grid.
Independent global cross-check: scipy differential_evolution (seeded, popsize
20, maxiter 300) on the penalised cost J (1 + 100 violation) (inf if unstable),
its result polished by SLSQP; reported as de_crosscheck.
"Converged" = feasible finish with J <= 1.001 J*.  A bound is "active" when
x* is within 1e-5 (relative) of it; a constraint when M is within 1e-4.
For problem B an optimum on an upper bound makes the script widen that bound
(x4) and solve again (reported as B_widened...).
"""
import cmath
import json
import math
import sys
import time
import multiprocessing as mp

import warnings

import numpy as np
from scipy import linalg, optimize, signal
from scipy.stats import qmc

SQ2 = math.sqrt(2.0)
warnings.filterwarnings('ignore', message='Values in x were outside bounds')
N_STARTS = 60
N_SCREEN = 4096
SEED = 12345
PTS_PER_DECADE = 250


# ----------------------------------------------------------------- plant
class Plant:
    def __init__(self, num, den, theta=0.0):
        self.num = np.atleast_1d(np.asarray(num, float))
        self.den = np.atleast_1d(np.asarray(den, float))
        self.theta = float(theta)
        self.poles = np.roots(self.den)
        self.zeros = np.roots(self.num) if len(self.num) > 1 else np.array([])
        self.n_rhp = int(np.sum(self.poles.real > 0))
        self.g0 = np.polyval(self.num, 0.0) / np.polyval(self.den, 0.0)

    def freq(self, s):
        return np.polyval(self.num, s) / np.polyval(self.den, s) * np.exp(-self.theta * s)

    def zoh_ss(self, h):
        """Exact ZOH discretisation with fractional delay (see header)."""
        A, B, C, _ = signal.tf2ss(self.num, self.den)
        n = A.shape[0]

        def ab(t):
            M = np.zeros((n + 1, n + 1))
            M[:n, :n] = A * t
            M[:n, n:] = B * t
            E = linalg.expm(M)
            return E[:n, :n], E[:n, n:]

        d = int(math.floor(self.theta / h + 1e-9))
        tau = self.theta - d * h
        if tau < 1e-9 * h:
            tau = 0.0
        Phi, _ = ab(h)
        Ea, G0 = ab(h - tau)
        _, Gt = ab(tau)
        G1 = Ea @ Gt
        return Phi, G0, G1, C, d

    def zoh_tf(self, h):
        """Returns (Bp, Ap), polynomials in z^-1, of y/w."""
        Phi, G0, G1, C, d = self.zoh_ss(h)
        n = Phi.shape[0]
        num0, den = signal.ss2tf(Phi, G0, C, np.zeros((1, 1)))
        num1, _ = signal.ss2tf(Phi, G1, C, np.zeros((1, 1)))
        b = np.zeros(d + n + 2)
        b[d:d + n + 1] += num0[0]
        b[d + 1:d + n + 2] += num1[0]
        return b, np.asarray(den, float)


# ----------------------------------------------------------- controller
def filter_poly(order, Tf, h):
    if order == 0:
        return np.array([1.0]), np.array([1.0])
    p = Tf / h
    if order == 1:
        f0 = 1.0 / (1.0 + p)
        f1 = p / (1.0 + p)
        return np.array([f0]), np.array([1.0, -f1])
    f0 = 1.0 / (p * p + SQ2 * p + 1.0)
    f1 = (2.0 * p * p + SQ2 * p) * f0
    f2 = -p * p * f0
    return np.array([f0]), np.array([1.0, -f1, -f2])


def pid_coeffs(x, order, N, h):
    Kp, Ti, Td = x['Kp'], x['Ti'], x['Td']
    N = x.get('N', N)  # a tuned N (problem C6)
    bi = Kp * h / Ti
    if order == 0:
        ad = Td / (Td + N * h)
        bd = Kp * N * ad
    else:
        ad = 0.0
        bd = Kp * Td / h
    return bi, ad, bd


def closed_loop_polys(x, order, N, h, Bp, Ap):
    """Y = [Bp Af (Nr R + Dc W_load)] / den (all polynomials in z^-1)."""
    Kp, b = x['Kp'], x.get('b', 1.0)
    bi, ad, bd = pid_coeffs(x, order, N, h)
    Bf, Af = filter_poly(order, x.get('Tf', 0.0), h)
    Dc = np.convolve([1.0, -1.0], [1.0, -ad])
    Iz = bi * np.convolve([0.0, 1.0], [1.0, -ad])
    Ny = Kp * Dc + Iz + bd * np.convolve([1.0, -1.0], [1.0, -1.0])
    Nr = Kp * b * Dc + Iz
    den = np.polyadd(np.convolve(np.convolve(Ap, Af), Dc)[::-1],
                     np.convolve(np.convolve(Bp, Bf), Ny)[::-1])[::-1]
    BA = np.convolve(Bp, Af)
    return np.convolve(BA, Nr), np.convolve(BA, Dc), den


def simulate_lfilter(x, order, N, h, Bp, Ap, n, kind):
    num_r, num_d, den = closed_loop_polys(x, order, N, h, Bp, Ap)
    with np.errstate(all='ignore'):
        if kind == 'setpoint':
            return 1.0 - signal.lfilter(num_r, den, np.ones(n))
        return -signal.lfilter(num_d, den, np.ones(n))


def simulate_loop(x, order, N, h, plant, n, kind):
    """Literal per-sample loop (for checking simulate_lfilter)."""
    Phi, G0, G1, C, d = plant.zoh_ss(h)
    Kp, Ti, Td, b = x['Kp'], x['Ti'], x['Td'], x.get('b', 1.0)
    bi, ad, bd = pid_coeffs(x, order, N, h)
    if order == 1:
        p = x['Tf'] / h
        f0, f1 = 1 / (1 + p), p / (1 + p)
    elif order == 2:
        p = x['Tf'] / h
        f0 = 1 / (p * p + SQ2 * p + 1)
        f1 = (2 * p * p + SQ2 * p) * f0
        f2 = -p * p * f0
    xs = np.zeros((Phi.shape[0], 1))
    w = np.zeros(n + 2)
    yf1 = yf2 = 0.0
    I = D = 0.0
    e = np.zeros(n)
    for k in range(n):
        y = float(C @ xs)
        r = 1.0 if kind == 'setpoint' else 0.0
        dist = 0.0 if kind == 'setpoint' else 1.0
        if order == 0:
            yf = y
        elif order == 1:
            yf = f0 * y + f1 * yf1
        else:
            yf = f0 * y + f1 * yf1 + f2 * yf2
        P = Kp * (b * r - yf)
        D = ad * D - bd * (yf - yf1)
        u = P + I + D
        I = I + bi * (r - yf)
        yf2, yf1 = yf1, yf
        w[k] = u + dist
        wa = w[k - d] if k - d >= 0 else 0.0
        wb = w[k - d - 1] if k - d - 1 >= 0 else 0.0
        xs = Phi @ xs + G0 * wa + G1 * wb
        e[k] = r - y
    return e


def C_of_s(x, order, N, s):
    Kp, Ti, Td = x['Kp'], x['Ti'], x['Td']
    N = x.get('N', N)
    if order == 0:
        return Kp * (1.0 + 1.0 / (Ti * s) + Td * s / (1.0 + Td * s / N))
    Tf = x['Tf']
    F = 1.0 / (Tf * s + 1.0) if order == 1 else 1.0 / ((Tf * s) ** 2 + SQ2 * Tf * s + 1.0)
    return Kp * (1.0 + 1.0 / (Ti * s) + Td * s) * F


# ------------------------------------------------- frequency-domain part
def loop_analysis(x, order, N, plant, want=('Ms', 'Mt', 'Mks'), density=1.0):
    """Nyquist stability and refined peaks. Returns dict."""
    N = x.get('N', N)
    feats = [1.0 / x['Ti']]
    if x['Td'] > 0:
        feats += [1.0 / x['Td']]
        if order == 0:
            feats += [N / x['Td']]
    if order > 0:
        feats += [1.0 / x['Tf']]
    feats += [abs(p) for p in plant.poles if abs(p) > 0]
    feats += [abs(z) for z in plant.zeros if abs(z) > 0]
    if plant.theta > 0:
        feats += [1.0 / plant.theta]
    K0 = x['Kp'] * plant.g0 / x['Ti']
    lo = 1e-3 * min(min(feats), abs(K0))
    hi = 1e3 * max(feats)
    npts = int(math.ceil(math.log10(hi / lo) * PTS_PER_DECADE * density)) + 1
    w = np.logspace(math.log10(lo), math.log10(hi), npts)

    def evalL(w):
        s = 1j * w
        Cs = C_of_s(x, order, N, s)
        return Cs, Cs * plant.freq(s)

    Cs, L = evalL(w)
    # subdivide where |L| is not small and the delay phase moves fast
    if plant.theta > 0:
        big = np.maximum(np.abs(L[:-1]), np.abs(L[1:])) > 0.3
        m = np.ceil(plant.theta * np.diff(w) / (0.2 / density)).astype(int)
        idx = np.nonzero(big & (m > 1))[0]
        if idx.size:
            if int(m[idx].sum()) > 2_000_000:
                return dict(stable=False, Z=None, reason='grid too large')
            extra = np.concatenate([np.linspace(w[i], w[i + 1], m[i] + 1)[1:-1] for i in idx])
            w = np.sort(np.concatenate([w, extra]))
            Cs, L = evalL(w)
    R = 1.0 + L
    steps = np.angle(R[1:] / R[:-1])
    arg0 = -math.pi / 2 if K0 > 0 else math.pi / 2
    first = cmath.phase(complex(R[0]) * cmath.exp(-1j * arg0))
    delta = first + steps.sum()
    Zf = plant.n_rhp - (2.0 * delta - math.pi) / (2.0 * math.pi)
    Z = int(round(Zf))
    ok = abs(Zf - Z) < 0.05 and np.max(np.abs(steps)) < 1.0
    out = dict(stable=bool(ok and Z == 0), Z=Zf, max_step=float(np.max(np.abs(steps))),
               w_lo=float(lo), w_hi=float(hi), npts=int(w.size))
    lw = np.log(w)
    funcs = {}
    th = plant.theta

    def Ls(lwv):
        s = 1j * math.exp(lwv)
        Cv = complex(C_of_s(x, order, N, s))
        G = complex(np.polyval(plant.num, s) / np.polyval(plant.den, s)) * cmath.exp(-th * s)
        return Cv, Cv * G

    if 'Ms' in want:
        funcs['Ms'] = (np.abs(1.0 / R), lambda v: abs(1.0 / (1.0 + Ls(v)[1])))
    if 'Mt' in want:
        funcs['Mt'] = (np.abs(L / R), lambda v: (lambda c, l: abs(l / (1.0 + l)))(*Ls(v)))
    if 'Mks' in want:
        funcs['Mks'] = (np.abs(Cs / R), lambda v: (lambda c, l: abs(c / (1.0 + l)))(*Ls(v)))
    for name, (vals, f) in funcs.items():
        vmax = vals.max()
        i_all = np.nonzero((vals[1:-1] >= vals[:-2]) & (vals[1:-1] >= vals[2:])
                           & (vals[1:-1] >= 0.95 * vmax))[0] + 1
        i_all = i_all[np.argsort(-vals[i_all])][:4]
        best, wbest = vmax, float(w[np.argmax(vals)])
        for i in i_all:
            r = optimize.minimize_scalar(lambda v: -f(v), bounds=(lw[i - 1], lw[i + 1]),
                                         method='bounded', options={'xatol': 1e-10})
            if -r.fun > best:
                best, wbest = -r.fun, math.exp(r.x)
        out[name] = float(best)
        out['w_' + name] = wbest
    return out


# ---------------------------------------------------------- problems
def ziegler_nichols(plant):
    """Ultimate point: arg G(j w180) = -pi, Ku = 1/|G(j w180)|, Tu = 2 pi/w180."""
    def phase(w):  # continuous phase for w >= 0 (constant numerator, LHP poles)
        return (float(np.angle(np.polyval(plant.num, 1j * w)))
                - float(np.sum(np.angle(1j * w - plant.poles))) - plant.theta * w)
    w180 = optimize.brentq(lambda w: phase(w) + math.pi, 1.0, 500.0, xtol=1e-14)
    Ku = 1.0 / abs(plant.freq(1j * w180))
    return w180, Ku, 2 * math.pi / w180


def make_problems():
    P = {}
    P['A'] = dict(desc='G=e^-s/(4s+1), filter order 2, load-IAE, horizon 25 s, Ts 0.01',
                  plant=Plant([1.0], [4.0, 1.0], 1.0), order=2, N=None, Ts=0.01, horizon=25.0,
                  objective='load-iae', limits={'Ms': 1.5, 'Mt': 1.2, 'Mks': 10.0},
                  ub={'Kp': 10.0, 'Ti': 10.0, 'Td': 5.0, 'Tf': 2.0}, fixed={'b': 1.0})
    P['B'] = dict(desc='G=10/((s-1)(s+10)), filter order 0 N=10, load-IE (Ti/Kp)',
                  plant=Plant([10.0], np.convolve([1.0, -1.0], [1.0, 10.0]), 0.0), order=0,
                  N=10.0, Ts=0.001, horizon=None, objective='load-ie',
                  limits={'Ms': 1.4, 'Mt': 1.4}, ub={'Kp': 20.0, 'Ti': 20.0, 'Td': 2.0},
                  fixed={'b': 1.0})
    plantC = Plant([1778.0], [1.0, 81.15, 1813.0], 0.0188)
    w180, Ku, Tu = ziegler_nichols(plantC)
    zn = dict(w180=w180, Ku=Ku, Tu=Tu)
    for tag, obj in [('C1', 'setpoint-ise'), ('C2', 'setpoint-iae'), ('C3', 'load-iae'),
                     ('C4', 'load-ise'), ('C5', 'load-ie')]:
        ub = {'Kp': Ku, 'Ti': Tu, 'Td': Tu}
        fixed = {}
        if obj.startswith('setpoint'):
            ub['b'] = 1.0
        else:
            fixed['b'] = 1.0
        P[tag] = dict(desc='G=1778/(s^2+81.15s+1813)e^-0.0188s, N=10, Ts 0.001, horizon 2 s, '
                           + obj, plant=plantC, order=0, N=10.0, Ts=0.001, horizon=2.0,
                      objective=obj, limits={'Ms': 1.4}, ub=ub, fixed=fixed, zn=zn)
    # N tuned (the tuner's --N tune) in (2, 100) (design::kTunedNMin, kTunedNMax), under
    # Ms 1.4 and Mks 6 (C1's optimum has Mks 9.44, Kp (1 + N) at w -> inf: the limit makes N
    # and Kp trade).
    P['C6'] = dict(desc='G=1778/(s^2+81.15s+1813)e^-0.0188s, N tuned in (2, 100), '
                        'Ts 0.001, horizon 2 s, setpoint-ise, Ms 1.4, Mks 6',
                   plant=plantC, order=0, N=None, Ts=0.001, horizon=2.0,
                   objective='setpoint-ise', limits={'Ms': 1.4, 'Mks': 6.0},
                   ub={'Kp': Ku, 'Ti': Tu, 'Td': Tu, 'b': 1.0, 'N': 100.0},
                   lb={'N': 2.0}, fixed={}, zn=zn)
    return P


PROBLEMS = make_problems()


class Problem:
    def __init__(self, name, spec):
        self.name = name
        self.s = spec
        self.names = list(spec['ub'].keys())
        self.zub = np.array([math.log(spec['ub'][k]) for k in self.names])
        lb = spec.get('lb', {})
        self.zlb = np.array([math.log(lb[k]) if k in lb else
                             math.log(1e-2) if k == 'b' else math.log(1e-4 * spec['ub'][k])
                             for k in self.names])
        self.plant = spec['plant']
        if spec['horizon'] is not None:
            self.Bp, self.Ap = self.plant.zoh_tf(spec['Ts'])
            self.n = int(round(spec['horizon'] / spec['Ts']))
        self._cache = {}

    def x_of(self, z):
        x = dict(self.s['fixed'])
        for k, v in zip(self.names, z):
            x[k] = math.exp(v)
        return x

    def evaluate(self, z, density=1.0):
        key = (tuple(np.round(np.asarray(z, float), 15)), density)
        if key in self._cache:
            return self._cache[key]
        x = self.x_of(z)
        fa = loop_analysis(x, self.s['order'], self.s['N'], self.plant,
                           want=tuple(self.s['limits'].keys()), density=density)
        J = self.cost(x) if fa['stable'] else float('inf')
        res = (J, fa)
        if len(self._cache) > 2000:
            self._cache.clear()
        self._cache[key] = res
        return res

    def cost(self, x):
        obj = self.s['objective']
        if obj == 'load-ie':
            return x['Ti'] / x['Kp']
        kind, crit = obj.split('-')
        e = simulate_lfilter(x, self.s['order'], self.s['N'], self.s['Ts'], self.Bp, self.Ap,
                             self.n, kind)
        if not np.all(np.isfinite(e)):
            return float('inf')
        return float(self.s['Ts'] * (np.sum(e * e) if crit == 'ise' else np.sum(np.abs(e))))

    def cons(self, z):
        J, fa = self.evaluate(z)
        if not fa['stable']:
            return -10.0 * np.ones(len(self.s['limits']))
        return np.array([1.0 - fa[k] / lim for k, lim in self.s['limits'].items()])

    def violation(self, z):
        J, fa = self.evaluate(z)
        if not fa['stable']:
            return float('inf')
        return float(max(0.0, max(fa[k] / lim - 1.0 for k, lim in self.s['limits'].items())))


def run_slsqp(name_z0):
    name, spec, z0, ftol = name_z0
    pb = Problem(name, spec)
    J0 = pb.evaluate(z0)[0]
    scale = J0 if np.isfinite(J0) and J0 > 0 else 1.0

    def f(z):
        J = pb.evaluate(z)[0]
        return (J / scale) if np.isfinite(J) else 1e6

    t0 = time.time()
    try:
        r = optimize.minimize(f, z0, method='SLSQP',
                              bounds=list(zip(pb.zlb, pb.zub)),
                              constraints=[{'type': 'ineq', 'fun': pb.cons}],
                              options={'maxiter': 400, 'ftol': ftol})
        z = np.clip(r.x, pb.zlb, pb.zub)
        msg, nit = r.message, int(r.nit)
    except Exception as exc:  # pragma: no cover
        z, msg, nit = np.asarray(z0), 'exception: %s' % exc, 0
    J, fa = pb.evaluate(z)
    return dict(z=[float(v) for v in z], J=J, viol=pb.violation(z), msg=str(msg), nit=nit,
                secs=time.time() - t0, z0=[float(v) for v in z0])


def pick_starts(pb, rng):
    sob = qmc.Sobol(d=len(pb.names), scramble=True, seed=SEED)
    U = sob.random(N_SCREEN)
    Z = pb.zlb + U * (pb.zub - pb.zlb)
    info = []
    for z in Z:
        J, fa = pb.evaluate(z)
        info.append((pb.violation(z), J))
    info = np.array(info)
    feas = np.nonzero(info[:, 0] == 0.0)[0]
    starts = []
    if feas.size:
        order = feas[np.argsort(info[feas, 1])]
        nbest = min(N_STARTS // 2, order.size)
        starts += list(order[:nbest])
        rest = order[nbest:]
        if rest.size:
            starts += list(rng.choice(rest, size=min(N_STARTS - nbest, rest.size), replace=False))
    if len(starts) < N_STARTS:
        stab = np.nonzero((info[:, 0] > 0) & np.isfinite(info[:, 0]))[0]
        stab = stab[np.argsort(info[stab, 0])]
        starts += list(stab[:N_STARTS - len(starts)])
    return Z[starts], int(feas.size), int(np.sum(np.isfinite(info[:, 0])))


def describe(pb, z, fa, J):
    x = pb.x_of(z)
    vars_ = {k: x[k] for k in pb.names}
    if 'N' in x:
        vars_['N'] = x['N']
    bounds = {}
    for i, k in enumerate(pb.names):
        bounds[k] = dict(upper=float(math.exp(pb.zub[i])), lower_box=float(math.exp(pb.zlb[i])),
                         upper_active=bool(z[i] >= pb.zub[i] - 1e-5),
                         lower_active=bool(z[i] <= pb.zlb[i] + 1e-5))
    cons = {}
    for k, lim in pb.s['limits'].items():
        cons[k] = dict(value=fa[k], limit=lim, w_peak=fa['w_' + k],
                       active=bool(fa[k] >= lim * (1 - 1e-4)))
    return vars_, bounds, cons


def solve(name, spec, pool, log):
    pb = Problem(name, spec)
    rng = np.random.default_rng(SEED)
    t0 = time.time()
    starts, nfeas, nstab = pick_starts(pb, rng)
    log('%s: screened %d Sobol points, %d stable, %d feasible; %d starts (%.1fs)'
        % (name, N_SCREEN, nstab, nfeas, len(starts), time.time() - t0))
    results = pool.map(run_slsqp, [(name, spec, z, 1e-12) for z in starts])
    good = [r for r in results if r['viol'] <= 1e-6 and np.isfinite(r['J'])]
    if not good:
        return dict(name=name, error='no feasible finish')
    best = min(good, key=lambda r: r['J'])
    # polish once more from the best finish
    pol = run_slsqp((name, spec, np.array(best['z']), 1e-14))
    if pol['viol'] <= 1e-6 and pol['J'] <= best['J']:
        best = pol
    # independent global cross-check with differential evolution
    def pen(z):
        J, fa = pb.evaluate(z)
        v = pb.violation(z)
        return 1e6 if not np.isfinite(J + v) else J * (1.0 + 100.0 * v)
    de = optimize.differential_evolution(pen, list(zip(pb.zlb, pb.zub)), seed=SEED,
                                         popsize=20, maxiter=300, tol=1e-10, polish=False)
    dep = run_slsqp((name, spec, np.array(de.x), 1e-14))
    de_out = dict(J_de_raw=float(de.fun), viol_de_raw=pb.violation(de.x), J_polished=dep['J'],
                  viol_polished=dep['viol'],
                  x_polished={k: math.exp(v) for k, v in zip(pb.names, dep['z'])})
    de_out['rel_diff_to_multistart'] = dep['J'] / best['J'] - 1.0
    if dep['viol'] <= 1e-6 and dep['J'] < best['J']:
        best = dep  # (equal to within round-off in every run so far)
    zb = np.array(best['z'])
    J, fa = pb.evaluate(zb)
    J2, fa2 = pb.evaluate(zb, density=4.0)
    nconv = sum(1 for r in good if r['J'] <= 1.001 * J)
    # distinct local optima (clusters of finishes in ln-parameter space)
    clusters = []
    for r in sorted(good, key=lambda r: r['J']):
        for c in clusters:
            if np.max(np.abs(np.array(r['z']) - np.array(c['z']))) < 0.02:
                c['count'] += 1
                break
        else:
            clusters.append(dict(z=r['z'], J=r['J'], count=1))
    vars_, bounds, cons = describe(pb, zb, fa2, J2)
    J_loop = None
    if pb.s['objective'] != 'load-ie':  # re-evaluate J* with the literal per-sample loop
        kind, crit = pb.s['objective'].split('-')
        e = simulate_loop(pb.x_of(zb), pb.s['order'], pb.s['N'], pb.s['Ts'], pb.plant, pb.n,
                          kind)
        J_loop = float(pb.s['Ts'] * (np.sum(e * e) if crit == 'ise' else np.sum(np.abs(e))))
    out = dict(name=name, description=pb.s['desc'], objective=pb.s['objective'],
               Ts=pb.s['Ts'], horizon=pb.s['horizon'], filter_order=pb.s['order'],
               N=pb.s['N'], fixed=pb.s['fixed'], x=vars_, J=J2, constraints=cons,
               bounds=bounds, stable=fa2['stable'], Nyquist_Z=fa2['Z'],
               n_starts=len(starts), n_feasible_finishes=len(good),
               n_converged_within_0p1pct=nconv,
               local_optima=[dict(x={k: math.exp(v) for k, v in zip(pb.names, c['z'])},
                                  J=c['J'], finishes=c['count']) for c in clusters[:8]],
               J_per_sample_loop=J_loop,
               de_crosscheck=de_out,
               recheck_dense_grid=dict(J_delta=J2 - J,
                                       peaks_rel_delta={k: fa2[k] / fa[k] - 1.0
                                                        for k in pb.s['limits']}),
               seconds=time.time() - t0)
    if 'zn' in pb.s:
        out['ziegler_nichols'] = pb.s['zn']
    log('%s: J*=%.10g x*=%s cons=%s conv=%d/%d (%.0fs)' % (
        name, J2, {k: round(v, 6) for k, v in vars_.items()},
        {k: round(v['value'], 7) for k, v in cons.items()}, nconv, len(good), out['seconds']))
    return out


# ---------------------------------------------------------- self-checks
def self_checks():
    chk = {}
    # 1. ZOH with fractional delay: for a step input y[k] = y_c(k h - theta)
    pl = Plant([1778.0], [1.0, 81.15, 1813.0], 0.0188)
    h = 0.001
    Bp, Ap = pl.zoh_tf(h)
    k = np.arange(200)
    yd = signal.lfilter(Bp, Ap, np.ones(200))
    A, B, C, _ = signal.tf2ss(pl.num, pl.den)
    yc = []
    for tk in k * h - pl.theta:   # y_c(t) = C int_0^t e^{As} ds B, exact via expm
        if tk <= 0:
            yc.append(0.0)
            continue
        M = np.zeros((3, 3))
        M[:2, :2] = A * tk
        M[:2, 2:] = B * tk
        yc.append(float(C @ linalg.expm(M)[:2, 2:]))
    yc = np.array(yc)
    chk['zoh_step_maxerr'] = float(np.max(np.abs(yd - yc)))
    # 2. lfilter closed loop vs literal per-sample loop
    errs = []
    for (plant, order, N, xx) in [
            (pl, 0, 10.0, dict(Kp=0.5, Ti=0.03, Td=0.005, b=0.7)),
            (Plant([1.0], [4.0, 1.0], 1.0), 2, None, dict(Kp=2.0, Ti=3.0, Td=0.3, Tf=0.05, b=1.0)),
            (Plant([1.0], [4.0, 1.0], 1.0), 1, None, dict(Kp=2.0, Ti=3.0, Td=0.3, Tf=0.05, b=0.5))]:
        hh = 0.001 if plant is pl else 0.01
        Bq, Aq = plant.zoh_tf(hh)
        for kind in ('setpoint', 'load'):
            e1 = simulate_lfilter(xx, order, N, hh, Bq, Aq, 1500, kind)
            e2 = simulate_loop(xx, order, N, hh, plant, 1500, kind)
            errs.append(float(np.max(np.abs(e1 - e2)) / np.max(np.abs(e2))))
    chk['lfilter_vs_loop_max_relerr'] = max(errs)
    # 3. Nyquist count on the unstable plant B vs the characteristic polynomial's roots
    pB = PROBLEMS['B']['plant']
    mism = 0
    rng = np.random.default_rng(1)
    for _ in range(300):
        xx = dict(Kp=math.exp(rng.uniform(math.log(0.1), math.log(50))),
                  Ti=math.exp(rng.uniform(math.log(0.01), math.log(20))),
                  Td=math.exp(rng.uniform(math.log(1e-3), math.log(2))), b=1.0)
        N = 10.0
        Kp, Ti, Td = xx['Kp'], xx['Ti'], xx['Td']
        # C = Kp (Ti s (1+Td s/N) + (1+Td s/N) + Ti Td s^2) / (Ti s (1+Td s/N))
        numC = Kp * np.polyadd(np.polyadd(np.polymul([Ti, 0], [Td / N, 1]), [Td / N, 1]),
                               [Ti * Td, 0, 0])
        denC = np.polymul([Ti, 0], [Td / N, 1])
        char = np.polyadd(np.polymul(denC, pB.den), np.polymul(numC, pB.num))
        st_poly = bool(np.all(np.roots(char).real < 0))
        st_nyq = loop_analysis(xx, 0, N, pB, want=())['stable']
        mism += int(st_poly != st_nyq)
    chk['nyquist_vs_roots_mismatches_of_300'] = mism
    # 4. delay loop: PI on 1/(s+1)e^{-s}; compare with the sampled (h=1e-3) closed-loop poles
    pl2 = Plant([1.0], [1.0, 1.0], 1.0)
    mism = 0
    Bq, Aq = pl2.zoh_tf(0.001)
    for Kp in np.linspace(0.2, 3.0, 15):
        xx = dict(Kp=Kp, Ti=1.0, Td=0.2, Tf=0.02, b=1.0)
        _, _, den = closed_loop_polys(xx, 1, None, 0.001, Bq, Aq)
        st_d = bool(np.max(np.abs(np.roots(den))) < 1.0)
        st_n = loop_analysis(xx, 1, None, pl2, want=())['stable']
        mism += int(st_d != st_n)
    chk['nyquist_vs_sampled_poles_mismatches_of_15'] = mism
    return chk


def main():
    outpath = sys.argv[1] if len(sys.argv) > 1 else None
    only = sys.argv[2].split(',') if len(sys.argv) > 2 else None
    log = lambda m: print(m, file=sys.stderr, flush=True)
    t0 = time.time()
    chk = self_checks()
    log('self-checks: %s' % chk)
    out = dict(generator='tests/reference/tuning_optima.py', numpy=np.__version__,
               scipy=__import__('scipy').__version__, self_checks=chk, problems=[])
    names = only or list(PROBLEMS.keys())
    with mp.Pool(2) as pool:
        for name in names:
            spec = PROBLEMS[name]
            res = solve(name, spec, pool, log)
            out['problems'].append(res)
            it = 0
            while name == 'B' and 'x' in res and it < 3:
                hit = [k for k, b in res['bounds'].items() if b['upper_active']]
                if not hit:
                    break
                it += 1
                spec = dict(spec, ub=dict(spec['ub']))
                for k in hit:
                    spec['ub'][k] *= 4.0
                spec['desc'] = PROBLEMS['B']['desc'] + ', widened bounds %s' % spec['ub']
                res = solve('B_widened%d' % it, spec, pool, log)
                out['problems'].append(res)
            if outpath:
                with open(outpath, 'w') as fh:
                    json.dump(out, fh, indent=1)
    out['total_seconds'] = time.time() - t0
    txt = json.dumps(out, indent=1)
    if outpath:
        with open(outpath, 'w') as fh:
            fh.write(txt + '\n')
    else:
        print(txt)


if __name__ == '__main__':
    main()
