//! The object's properties from a probing push (thesis §6.4.1's future work).
//!
//! While the object slides and the hands press on it, the force they measure follows Eq. (63),
//! F = μ M g + M ẍ, with x the object's position, which the hands' encoder kinematics measure
//! (the hands touch it). Integrating twice from a chunk's start t₀ (τ = t − t₀) removes the
//! need to differentiate x:
//!
//!   J(τ) = ∬ F = μ M g τ²/2 + M (x − x₀) − M ẋ₀ τ,
//!
//! linear in c = μ M g, M and the chunk's unknown initial momentum M ẋ₀. The fit pools the
//! chunks (each with its own initial momentum, eliminated per chunk), so samples where the hands
//! lost the object can be left out between chunks; the force's chatter, the arm's spring and the
//! servos' oscillations all integrate out, since F and x are measured at the same body. M is
//! separable from c only where the acceleration changes within a chunk: the probe's push
//! alternates between accelerations. Standard errors are leave-one-chunk-out jackknife
//! estimates, so they reflect how the chunks disagree, not an assumed noise model.

/// Standard gravity [m/s²].
pub use wbc_model::G;

/// One control cycle's measurement while sliding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlideSample {
    /// Time [s].
    pub t: f64,
    /// The object's position: the pressing hands' x from the encoders [m].
    pub x: f64,
    /// The hands' force on the object along x, averaged over the cycle that ends at `t` [N].
    pub f: f64,
}

/// The fitted object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Mass M [kg].
    pub mass_kg: f64,
    /// Its standard error [kg].
    pub mass_sigma_kg: f64,
    /// Friction force while sliding, μ M g [N]: the force that keeps it moving, F_max.
    pub friction_force_n: f64,
    /// Its standard error [N].
    pub friction_force_sigma_n: f64,
    /// μ.
    pub friction: f64,
    /// Its standard error.
    pub friction_sigma: f64,
    /// Samples used.
    pub samples: usize,
    /// Chunks pooled.
    pub chunks: usize,
    /// RMS of the object's acceleration about each chunk's mean, from the fit's regressor
    /// [m/s²]: how strongly the push varied the acceleration (mass needs it).
    pub acceleration_rms_mps2: f64,
}

/// Per chunk: the sums of the normal equations after the chunk's momentum term is projected
/// out (Frisch–Waugh), over regressors u = τ²/2, w = x − x₀ and the response J.
#[derive(Debug, Clone, Copy, Default)]
struct ChunkSums {
    uu: f64,
    uw: f64,
    ww: f64,
    uj: f64,
    wj: f64,
    n: usize,
    acc2: f64,
    dur: f64,
}

impl std::ops::AddAssign for ChunkSums {
    fn add_assign(&mut self, o: Self) {
        self.uu += o.uu;
        self.uw += o.uw;
        self.ww += o.ww;
        self.uj += o.uj;
        self.wj += o.wj;
        self.n += o.n;
        self.acc2 += o.acc2;
        self.dur += o.dur;
    }
}

/// One sample of a chunk: τ [s], u = τ²/2 [s²], w = x − x₀ [m], J = ∬F [N s²].
#[derive(Debug, Clone, Copy, Default)]
struct Row {
    tau: f64,
    u: f64,
    w: f64,
    j: f64,
}

fn chunk_sums(s: &[SlideSample]) -> Option<ChunkSums> {
    if s.len() < 8 {
        return None;
    }
    let (t0, x0) = (s[0].t, s[0].x);
    // J by integrating twice: I over each cycle with the cycle's mean force, then J by the
    // trapezoid rule.
    let mut rows = Vec::with_capacity(s.len());
    let (mut i, mut j) = (0.0, 0.0);
    rows.push(Row::default());
    for k in 1..s.len() {
        let h = s[k].t - s[k - 1].t;
        if h.is_nan() || h <= 0.0 {
            return None;
        }
        let i_next = i + s[k].f * h;
        j += 0.5 * (i + i_next) * h;
        i = i_next;
        let tau = s[k].t - t0;
        rows.push(Row {
            tau,
            u: 0.5 * tau * tau,
            w: s[k].x - x0,
            j,
        });
    }
    // Project τ out of u, w, J (regression through the origin, as all start at 0).
    let tt: f64 = rows.iter().map(|r| r.tau * r.tau).sum();
    let proj = |f: fn(&Row) -> f64| rows.iter().map(|r| r.tau * f(r)).sum::<f64>() / tt;
    let (bu, bw, bj) = (proj(|r| r.u), proj(|r| r.w), proj(|r| r.j));
    let mut c = ChunkSums {
        n: s.len(),
        dur: s[s.len() - 1].t - t0,
        ..Default::default()
    };
    for r in &rows {
        let (u, w, jj) = (r.u - bu * r.tau, r.w - bw * r.tau, r.j - bj * r.tau);
        c.uu += u * u;
        c.uw += u * w;
        c.ww += w * w;
        c.uj += u * jj;
        c.wj += w * jj;
    }
    // The acceleration about its mean: x − x₀ less its best line-and-parabola, via the
    // second differences of x.
    let n = s.len();
    let accs: Vec<f64> = (1..n - 1)
        .map(|k| {
            let (h1, h2) = (s[k].t - s[k - 1].t, s[k + 1].t - s[k].t);
            2.0 * ((s[k + 1].x - s[k].x) / h2 - (s[k].x - s[k - 1].x) / h1) / (h1 + h2)
        })
        .collect();
    // Smoothed over 25 ms so that the encoder steps do not dominate.
    let win = 5usize.min(accs.len());
    let smooth: Vec<f64> = accs
        .windows(win)
        .map(|w| w.iter().sum::<f64>() / win as f64)
        .collect();
    let mean = smooth.iter().sum::<f64>() / smooth.len().max(1) as f64;
    c.acc2 = smooth.iter().map(|a| (a - mean).powi(2)).sum::<f64>()
        * (c.dur / smooth.len().max(1) as f64);
    Some(c)
}

/// (c = μ M g, M) from pooled sums.
fn solve(s: &ChunkSums) -> Option<(f64, f64)> {
    let det = s.uu * s.ww - s.uw * s.uw;
    // The regressors must not be (nearly) collinear: an acceleration that never changed.
    if det.is_nan() || det <= 1e-9 * s.uu * s.ww {
        return None;
    }
    let c = (s.ww * s.uj - s.uw * s.wj) / det;
    let m = (s.uu * s.wj - s.uw * s.uj) / det;
    Some((c, m))
}

/// Fits F = c + (M + `sensed_mass_kg`) ẍ over the chunks; `sensed_mass_kg` is the mass between
/// the force sensors and the object (the hands), which the sensors also accelerate. `None` with
/// fewer than 3 usable chunks, or when the acceleration never changed.
pub fn fit(chunks: &[&[SlideSample]], sensed_mass_kg: f64) -> Option<Estimate> {
    let sums: Vec<ChunkSums> = chunks.iter().filter_map(|c| chunk_sums(c)).collect();
    let k = sums.len();
    if k < 3 {
        return None;
    }
    let mut all = ChunkSums::default();
    for s in &sums {
        all += *s;
    }
    let params = |s: &ChunkSums| -> Option<(f64, f64, f64)> {
        let (c, m_total) = solve(s)?;
        let m = m_total - sensed_mass_kg;
        Some((c, m, c / (m * G)))
    };
    let (c, m, mu) = params(&all)?;
    // Leave-one-chunk-out jackknife.
    let mut loo = Vec::with_capacity(k);
    for i in 0..k {
        let mut s = ChunkSums::default();
        for (j, x) in sums.iter().enumerate() {
            if j != i {
                s += *x;
            }
        }
        loo.push(params(&s)?);
    }
    let kf = k as f64;
    let se = |f: &dyn Fn(&(f64, f64, f64)) -> f64| {
        let mean = loo.iter().map(f).sum::<f64>() / kf;
        ((kf - 1.0) / kf * loo.iter().map(|p| (f(p) - mean).powi(2)).sum::<f64>()).sqrt()
    };
    Some(Estimate {
        mass_kg: m,
        mass_sigma_kg: se(&|p| p.1),
        friction_force_n: c,
        friction_force_sigma_n: se(&|p| p.0),
        friction: mu,
        friction_sigma: se(&|p| p.2),
        samples: all.n,
        chunks: k,
        acceleration_rms_mps2: (all.acc2 / all.dur.max(1e-9)).sqrt(),
    })
}

/// Low-pass filter of first order with time constant τ [s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPass {
    /// Time constant [s].
    pub tau: f64,
    /// Current output.
    pub y: Option<f64>,
}

impl LowPass {
    /// A filter with time constant `tau` [s].
    pub fn new(tau: f64) -> Self {
        Self { tau, y: None }
    }

    /// Filters `x` over a step of `dt` [s].
    pub fn update(&mut self, x: f64, dt: f64) -> f64 {
        let y = match self.y {
            None => x,
            Some(y) => y + (x - y) * (dt / (self.tau + dt)),
        };
        self.y = Some(y);
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box of `m` kg, friction force `c`, pushed with an acceleration that alternates ± `a`
    /// every `half` s around a base speed, with a 6 Hz ripple of its own (the arm's spring)
    /// and chattering force noise; simulated at 1 ms, measured every 5 ms (the force as the
    /// cycle's mean, the position at its end).
    fn simulate(m: f64, c: f64, a: f64, half: f64, noise_n: f64) -> Vec<SlideSample> {
        let h = 0.001;
        let (mut x, mut v) = (0.0, 0.05);
        let mut out = Vec::new();
        let w = 2.0 * std::f64::consts::PI * 6.0;
        let mut f_sum = 0.0;
        for k in 1..=3000 {
            let t = k as f64 * h;
            let acc = if ((t / half) as i64) % 2 == 0 { a } else { -a };
            let ripple = 0.3 * (w * t).sin();
            // Zero-mean chatter: the golden angle's sines, uncorrelated from step to step.
            let noise = (k as f64 * 2.399_963_229_728_653).sin();
            f_sum += c + m * (acc + ripple) + noise * noise_n;
            v += (acc + ripple) * h;
            x += v * h;
            if k % 5 == 0 {
                out.push(SlideSample {
                    t,
                    x,
                    f: f_sum / 5.0,
                });
                f_sum = 0.0;
            }
        }
        out
    }

    #[test]
    fn alternating_accelerations_separate_mass_and_friction() {
        let (m, mu) = (12.0, 0.35);
        let c = mu * m * G;
        let s = simulate(m + 0.6, c, 0.4, 0.25, 10.0);
        let chunks: Vec<&[SlideSample]> = s.chunks(100).collect();
        let e = fit(&chunks, 0.6).unwrap();
        assert!((e.mass_kg - m).abs() < 0.05 * m, "{e:?}");
        assert!((e.friction - mu).abs() < 0.05 * mu, "{e:?}");
        assert!((e.friction_force_n - c).abs() < 0.02 * c, "{e:?}");
        assert!(e.mass_sigma_kg > 0.0 && e.mass_sigma_kg < 1.0, "{e:?}");
        assert_eq!(e.chunks, 6);
        assert!(e.acceleration_rms_mps2 > 0.3, "{e:?}");
    }

    #[test]
    fn a_constant_acceleration_or_too_few_chunks_is_not_enough() {
        let mut s = Vec::new();
        for k in 0..400 {
            let t = k as f64 * 0.005;
            s.push(SlideSample {
                t,
                x: 0.05 * t + 0.1 * t * t,
                f: 30.0 + 10.0 * 0.2,
            });
        }
        let chunks: Vec<&[SlideSample]> = s.chunks(100).collect();
        assert!(fit(&chunks, 0.0).is_none());
        let two: Vec<&[SlideSample]> = s.chunks(200).collect();
        assert!(fit(&two, 0.0).is_none());
    }
}
