"""The analytic viscoelastic cantilever of the creep-plate case: Euler-Bernoulli bending with the
correspondence principle, solved in the Laplace domain over the cantilever's modes and brought
back to time by the Fourier-series inversion (Dubner & Abate 1968, Crump 1976).

The load on the plate of the paper's case 3.1 rises in 10 ms, while its first bending period is
21 ms (Mitchell's constants), so the response is dynamic: the reference keeps the inertia. Per
unit width, with bending stiffness D and mass rho h per unit area,

    D* w'''' + rho h s^2 w = p(x, s),   w(0) = w'(0) = 0,   w''(L) = w'''(L) = 0,

D*(s) the Carson transform (s times the Laplace transform of the relaxation function) of the
plate-strip stiffness h^3/12 * 4 G (3 K + G) / (3 K + 4 G) (cylindrical bending, a periodic
strip) or of the beam stiffness h^3/12 * 9 K G / (3 K + G) (free edges), with
G*(s) = G [g_inf + sum_k g_k s / (s + 1/tau_k)] (the Prony series of peri/lps-visco) and K
constant. On the clamped-free modes phi_n (beta_n L the roots of 1 + cos cosh = 0, int phi^2 = L)

    w(x, s) = sum_n phi_n(x) int p phi_n dx / (rho h L (s^2 + beta_n^4 D*(s) / (rho h))).

The load is the traction sigma(t) h on the end face spread over the last three particle layers
(as the input applies it); the deflection is taken where the input measures it, the middle of
the free-end layer (x = L - dx/2)."""
import numpy as np

L = 0.2
H = 0.003
T0, T1 = 0.01, 0.02


def cantilever_roots(n):
    """beta_n L for n modes: Newton from the asymptotic (2 n - 1) pi / 2."""
    roots = []
    for k in range(1, n + 1):
        x = (2 * k - 1) * np.pi / 2 + (0.3042 if k == 1 else 0.0)
        for _ in range(50):
            # f = 1 + cos x cosh x, scaled by exp(-x) to stay finite
            c, s = np.cos(x), np.sin(x)
            e = np.exp(-x)
            f = e + c * (1 + e * e) / 2
            df = -e + (-s * (1 + e * e) + c * (1 - e * e)) / 2 - f
            step = f / df
            x -= step
            if abs(step) < 1e-15 * x:
                break
        roots.append(x)
    return np.array(roots)


def mode_shape(beta, x):
    """Clamped-free mode of wavenumber beta on [0, L], written without the cancellation of
    cosh - sigma sinh at large beta L."""
    bl = beta * L
    e = np.exp(-bl)
    denom = (1 - e * e) / 2 + np.sin(bl) * e          # (sinh bL + sin bL) e^{-bL}
    one_minus_sigma = (-e * e + (np.sin(bl) - np.cos(bl)) * e) / denom
    one_plus_sigma = 2 - one_minus_sigma
    bx = beta * x
    # cosh bx - sigma sinh bx = e^{-bx} (1 + sigma) / 2 + e^{bx} (1 - sigma) / 2
    hyper = np.exp(-bx) * one_plus_sigma / 2 + np.exp(bx - bl) * (one_minus_sigma / e) / 2
    sigma = 1 - one_minus_sigma
    return hyper - np.cos(bx) + sigma * np.sin(bx)


def carson_shear(s, shear, prony):
    g_inf = 1 - sum(g for g, _ in prony)
    value = g_inf * np.ones_like(s)
    for g, tau in prony:
        value = value + g * s / (s + 1 / tau)
    return shear * value


def stiffness(s, bulk, shear, prony, edges):
    g = carson_shear(s, shear, prony)
    if edges == "periodic":
        modulus = 4 * g * (3 * bulk + g) / (3 * bulk + 4 * g)
    else:
        modulus = 9 * bulk * g / (3 * bulk + g)
    return modulus * H ** 3 / 12


class Cantilever:
    def __init__(self, bulk, shear, prony, rho, dx, edges, modes=60):
        self.bulk, self.shear, self.prony, self.rho, self.edges = bulk, shear, prony, rho, edges
        self.beta = cantilever_roots(modes) / L
        self.x_measure = L - dx / 2
        self.load_length = 3 * dx
        # int over the loaded strip of phi_n / load_length (Gauss-Legendre, 32 points)
        nodes, weights = np.polynomial.legendre.leggauss(32)
        x = L - self.load_length / 2 + nodes * self.load_length / 2
        self.load_weight = np.array([np.sum(weights * mode_shape(b, x)) / 2 for b in self.beta])
        self.phi_measure = np.array([mode_shape(b, self.x_measure) for b in self.beta])

    def receptance(self, s):
        """Deflection at the measuring point for a unit force per unit width: an array over s."""
        d = stiffness(s, self.bulk, self.shear, self.prony, self.edges)
        m = self.rho * H
        total = np.zeros_like(s, dtype=complex)
        for b, wl, phi in zip(self.beta, self.load_weight, self.phi_measure):
            total += phi * wl / (m * L * (s * s + b ** 4 * d / m))
        return total

    def static_compliance(self):
        """Tip compliance of the elastic (instantaneous) beam under the same load from beam
        theory, for checking the modal sum."""
        d = stiffness(np.array([1e12]), self.bulk, self.shear, self.prony, self.edges)[0].real
        # unit force spread over [L - a, L], deflection at x_measure (superposition of point loads)
        nodes, weights = np.polynomial.legendre.leggauss(32)
        a = self.load_length
        xs = L - a / 2 + nodes * a / 2
        x = self.x_measure
        total = 0.0
        for xi, wi in zip(xs, weights):
            lo, hi = min(x, xi), max(x, xi)
            total += wi / 2 * lo ** 2 * (3 * hi - lo) / (6 * d)
        return total


def load_transform(s, sigma0):
    """Laplace transform of the force per unit width sigma(t) h: ramp to T0, hold, release at T1."""
    return sigma0 * H * ((1 - np.exp(-s * T0)) / (T0 * s * s) - np.exp(-s * T1) / s)


def invert(transform, times, span=0.09, terms=200000):
    """f(t) from F(s) on the line a + i k pi / T (T = span / 2): Fourier-series inversion, valid
    for t < span; the aliasing error is about exp(-2 a T) = 1e-8 of the response."""
    half = span / 2
    a = 9.0 / half
    k = np.arange(terms + 1)
    s = a + 1j * k * np.pi / half
    values = transform(s)
    values[0] *= 0.5
    result = np.empty(len(times))
    for i, t in enumerate(times):
        result[i] = np.exp(a * t) / half * np.real(np.sum(values * np.exp(1j * k * np.pi * t / half)))
    return result


def deflection(times, sigma0, bulk, shear, prony, rho, dx, edges, modes=60):
    beam = Cantilever(bulk, shear, prony, rho, dx, edges, modes)
    return invert(lambda s: beam.receptance(s) * load_transform(s, sigma0), np.asarray(times))


def self_check():
    """The modal sum gives beam theory's static compliance, and the inversion of an elastic
    beam's ramp response equals the closed-form modal one, (t - sin(w t) / w) / w^2 per mode."""
    beam = Cantilever(14.9e9, 14.9e9, [], 2200.0, 1e-3, "periodic")
    static = beam.static_compliance()
    modal = beam.receptance(np.array([1e-9 + 0j]))[0].real
    assert abs(modal / static - 1) < 1e-5, (modal, static)
    times = np.linspace(0.0, 0.03, 31)
    numeric = invert(lambda s: beam.receptance(s) / (s * s), times)
    d = stiffness(np.array([1.0]), beam.bulk, beam.shear, [], "periodic")[0].real
    m = beam.rho * H
    exact = np.zeros_like(times)
    for b, wl, phi in zip(beam.beta, beam.load_weight, beam.phi_measure):
        w = b * b * np.sqrt(d / m)
        exact += phi * wl / (m * L) * (times - np.sin(w * times) / w) / w ** 2
    error = np.max(np.abs(numeric - exact)) / np.max(np.abs(exact))
    assert error < 1e-6, error
    return static, error


if __name__ == "__main__":
    static, error = self_check()
    print(f"static compliance {static:.6e} m per N/m; inversion error {error:.2e}")
