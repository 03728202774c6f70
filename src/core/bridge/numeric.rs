//! Bracketed one-dimensional solvers shared by the Young-Laplace and transfer-ratio solves.
//! Both are Brent's methods: they never leave their bracket, so a wrong root can only come from
//! a wrong bracket, which the callers check for.

/// A root of `f` in `[a, b]`, given `f(a)` and `f(b)` of opposite signs (Brent's method).
/// `f` may return any finite value of the right sign where the true function is undefined
/// (a sentinel), which makes the method fall back to bisection there.
/// Returns the root and the value of `f` there.
pub fn brent_root<F>(
    mut f: F,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    x_tol: f64,
    max_iter: usize,
) -> Option<(f64, f64)>
where
    F: FnMut(f64) -> f64,
{
    if fa == 0.0 {
        return Some((a, fa));
    }
    if fb == 0.0 {
        return Some((b, fb));
    }
    if fa.signum() == fb.signum() || !fa.is_finite() || !fb.is_finite() {
        return None;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..max_iter {
        if fb.signum() == fc.signum() {
            (c, fc) = (a, fa);
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, fa) = (b, fb);
            (b, fb) = (c, fc);
            (c, fc) = (a, fa);
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * x_tol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Some((b, fb));
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    None
}

/// The minimum of `f` on `[a, c]` (Brent's parabolic/golden-section method); `f` should be
/// unimodal there. Returns the abscissa and the value.
pub fn brent_min<F>(mut f: F, a: f64, c: f64, x_tol: f64, max_iter: usize) -> (f64, f64)
where
    F: FnMut(f64) -> f64,
{
    const GOLD: f64 = 0.381_966_011_250_105_1;
    let (mut lo, mut hi) = (a.min(c), a.max(c));
    let mut x = lo + GOLD * (hi - lo);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..max_iter {
        let mid = 0.5 * (lo + hi);
        let tol1 = x_tol + 1e-15 * x.abs();
        let tol2 = 2.0 * tol1;
        if (x - mid).abs() <= tol2 - 0.5 * (hi - lo) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            if p.abs() < (0.5 * q * e).abs() && p > q * (lo - x) && p < q * (hi - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - lo < tol2 || hi - u < tol2 {
                    d = tol1.copysign(mid - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= mid { lo - x } else { hi - x };
            d = GOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = f(u);
        if fu <= fx {
            if u >= x {
                lo = x;
            } else {
                hi = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                lo = u;
            } else {
                hi = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, fx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root_of_a_cubic_and_refusal_without_a_sign_change() {
        let f = |x: f64| x * x * x - 2.0 * x - 5.0;
        let (x, _) = brent_root(f, 2.0, 3.0, f(2.0), f(3.0), 1e-15, 100).unwrap();
        assert!((x - 2.094_551_481_542_326_5).abs() < 1e-14);
        assert!(brent_root(f, 3.0, 4.0, f(3.0), f(4.0), 1e-15, 100).is_none());
    }

    #[test]
    fn minimum_of_a_shifted_quartic() {
        let (x, fx) = brent_min(
            |x| (x - 0.7).powi(4) + 1.5 * (x - 0.7).powi(2) + 3.0,
            -2.0,
            5.0,
            1e-10,
            200,
        );
        assert!((x - 0.7).abs() < 1e-7);
        assert!((fx - 3.0).abs() < 1e-13);
    }
}
#[cfg(test)]
mod probe {
    #[test]
    fn step() {
        let f = |x: f64| if x < 0.3 { 0.2 - x * 0.1 } else { -10.0 };
        println!(
            "{:?}",
            super::brent_root(f, 0.0, 1.0, f(0.0), f(1.0), 1e-15, 300)
        );
    }
}
