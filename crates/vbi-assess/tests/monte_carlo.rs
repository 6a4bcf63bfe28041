//! The traffic Monte Carlo against closed forms: Poisson counts alone, a lognormal damage rate and
//! its survival conditioning, a draw's damage as Miner's sum of the scaled cycles, the standard error's
//! 1/√n, determinism, bad settings refused by name.
use vbi_assess::damage::{StressHistories, Years};
use vbi_assess::monte_carlo::{grid_damage, run, scaled_damage, Band, McInput, McOptions, BATCHES, GRID_TOL};
use vbi_fatigue::damage::TrafficMix;
use vbi_fatigue::rainflow::{count, Residue};
use vbi_fatigue::sn::{Ec3, Factors, SnCurve};

/// N = 2·10⁶ (71/Δσ)³ without knee or cut-off: the damage of stresses scaled by a is a³ times.
struct Slope3;
impl SnCurve for Slope3 {
    fn cycles_to_failure(&self, range: f64, _min: f64, _max: f64) -> f64 {
        2e6 * (71.0 / range).powi(3)
    }
    fn label(&self) -> String {
        "slope 3".into()
    }
}

/// `n` full cycles 0 → `amp` → 0.
fn history(train: &str, n: usize, amp: f64) -> StressHistories {
    let mut s = vec![0.0];
    for _ in 0..n {
        s.extend([amp, 0.0]);
    }
    StressHistories { train: train.into(), time: (0..s.len()).map(|k| k as f64).collect(), stress: vec![s] }
}

fn normal_cdf(x: f64) -> f64 {
    // Abramowitz & Stegun 7.1.26 on erf (|error| < 1.5e-7)
    let t = 1.0 / (1.0 + 0.3275911 * x.abs() / std::f64::consts::SQRT_2);
    let y =
        1.0 - (((((1.061405429 * t - 1.453152027) * t) + 1.421413741) * t - 0.284496736) * t + 0.254829592) * t * (-(x * x) / 2.0).exp();
    0.5 * (1.0 + if x >= 0.0 { y } else { -y })
}

struct Case {
    points: Vec<(String, String)>,
    histories: Vec<StressHistories>,
    mix: TrafficMix,
}

fn one_train(per_day: f64, cycles: usize, amp: f64) -> Case {
    Case {
        points: vec![("p".into(), "m".into())],
        histories: vec![history("a", cycles, amp)],
        mix: TrafficMix { name: "t".into(), trains: vec![("a".into(), per_day)] },
    }
}

fn bands(c: &Case, curve: &dyn SnCurve, years: Years, opt: &McOptions) -> vbi_assess::monte_carlo::MemberBand {
    bands_with(c, curve, years, opt, None)
}

/// [`bands`] with the model's parameters drawn.
fn bands_with(
    c: &Case,
    curve: &dyn SnCurve,
    years: Years,
    opt: &McOptions,
    model: Option<&vbi_assess::monte_carlo::ModelUncertainty>,
) -> vbi_assess::monte_carlo::MemberBand {
    let curves = [curve];
    let input = McInput {
        points: &c.points,
        dead: &[0.0],
        histories: &c.histories,
        curves: &curves,
        mix: &c.mix,
        residue: Residue::Half,
        years,
        model,
        speeds: None,
    };
    run(&input, opt).unwrap().remove(0)
}

#[test]
fn poisson_counts_alone_give_the_closed_form_band() {
    // one train 2 a day, 65 of 100 years past: N_past ~ Poisson(λ = 47 450), D_past = N D₁
    let c = one_train(2.0, 3, 100.0);
    let years = Years { service: 100.0, past: 65.0 };
    let opt = McOptions { draws: 4000, seed: 7, growth: 0.0, load_cov: 0.0, speed_cov: 0.0, speed_verify: 0.0 };
    let b = bands(&c, &Slope3, years, &opt);
    let d1 = 3.0 / (2e6 * (71.0f64 / 100.0).powi(3));
    let lambda = 365.0 * 2.0 * 65.0;
    let (mean, sd) = (lambda * d1, lambda.sqrt() * d1);
    // nearest-rank quantiles of n draws: standard error √(p(1−p)/n)/φ(z) standard deviations
    // (0.047 sd at P5/P95, 0.020 at P50 for n = 4000); four of them
    let tol = |p: f64, z: f64| {
        4.0 * (p * (1.0 - p) / opt.draws as f64).sqrt() / ((-(z * z) / 2.0f64).exp() / (2.0 * std::f64::consts::PI).sqrt()) * sd
    };
    assert!((b.past.p50 - mean).abs() < tol(0.5, 0.0), "P50 {} against {mean}", b.past.p50);
    assert!((b.past.p5 - (mean - 1.645 * sd)).abs() < tol(0.05, 1.645), "P5 {}", b.past.p5);
    assert!((b.past.p95 - (mean + 1.645 * sd)).abs() < tol(0.05, 1.645), "P95 {}", b.past.p95);
    assert_eq!(b.survival, 1.0);
}

#[test]
fn survival_conditioning_of_a_lognormal_damage_rate() {
    // slope 3, no cut-off: D_past = N D₁ a³ with ln a ~ N(−σ²/2, σ²): ln D_past is normal with
    // mean ln(λ D₁) − 3σ²/2 and sd 3σ (the Poisson scatter, 1/√λ = 0.1 %, is negligible beside 3σ)
    let n_day = 30.0;
    let c = one_train(n_day, 1, 100.0);
    let years = Years { service: 100.0, past: 65.0 };
    let opt = McOptions { draws: 8000, seed: 3, growth: 0.0, load_cov: 0.3, speed_cov: 0.0, speed_verify: 0.0 };
    let b = bands(&c, &Slope3, years, &opt);
    let sigma = (1.0f64 + 0.09).ln().sqrt();
    let d1 = 1.0 / (2e6 * (71.0f64 / 100.0).powi(3));
    let lambda = 365.0 * n_day * 65.0;
    let mu = (lambda * d1).ln() - 1.5 * sigma * sigma;
    let p_survive = normal_cdf(-mu / (3.0 * sigma));
    let se = (p_survive * (1.0 - p_survive) / opt.draws as f64).sqrt();
    assert!((0.2..0.8).contains(&p_survive), "the case tests the conditioning ({p_survive})");
    assert!((b.survival - p_survive).abs() < 4.0 * se, "survival {} against {p_survive} (se {se})", b.survival);
    // given survival, ln a lies below u = −mu/3 + ln-mean shift; the conditional median of ln a is
    // the normal quantile at Φ(u')/2, and the remaining life falls with a: RFL(a) = (1 − λD₁a³)/(365·n·D₁a³)
    let m_ln_a = -0.5 * sigma * sigma;
    let u = (-(lambda * d1).ln() / 3.0 - m_ln_a) / sigma; // standardised threshold of ln a
    let target = normal_cdf(u) / 2.0;
    // invert Φ by bisection
    let (mut lo, mut hi) = (-10.0, u);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if normal_cdf(mid) < target {
            lo = mid
        } else {
            hi = mid
        }
    }
    let a = (m_ln_a + sigma * 0.5 * (lo + hi)).exp();
    let dp = lambda * d1 * a.powi(3);
    let rfl = (1.0 - dp) / (365.0 * n_day * d1 * a.powi(3));
    let got = b.remaining_given_survival.unwrap().p50;
    // the conditional median of ~ p_survive·n draws, quantile SE ≈ 0.02 sd of ln a here: 5 % in RFL covers 4 of them
    assert!((got / rfl - 1.0).abs() < 0.05, "RFL given survival {got} against {rfl}");
}

#[test]
fn a_draws_damage_is_miners_sum_of_the_scaled_cycles() {
    // a spectrum across category 71's knee (52.3 MPa) and cut-off (28.7 MPa), ranges 5 … 150 MPa,
    // with a dead load and the §7.2.1 rule: the damage is not a power of the load factor
    let mut s = vec![0.0];
    for k in 0..60 {
        s.extend([5.0 * 1.06f64.powi(k), -2.0 * 1.03f64.powi(k)]);
    }
    let ec3 = Ec3::category(71.0, Factors::default()).unwrap().with_mean_stress(vbi_fatigue::sn::MeanStress::NonWelded60);
    let cycles = count("spectrum", &s, Residue::Half).unwrap();
    for a in [0.5, 0.93, 1.0, 1.37, 2.2] {
        let scaled: Vec<_> = cycles.iter().map(|c| vbi_fatigue::rainflow::Cycle { range: a * c.range, mean: a * c.mean, ..*c }).collect();
        let want = vbi_fatigue::damage::miner(&scaled, &ec3, -20.0);
        let got = scaled_damage(&cycles, &ec3, -20.0, a);
        assert!((got - want).abs() <= 1e-14 * want, "a = {a}: {got} against {want}");
    }
    assert!(
        scaled_damage(&cycles, &ec3, -20.0, 2.0) > 2f64.powi(3) * scaled_damage(&cycles, &ec3, -20.0, 1.0),
        "cycles rise above the cut-off"
    );
    // the checked grid against direct sums everywhere over ln a ∈ [−0.6, 0.6]: within 1 % (the
    // issue's criterion), the verified midpoint error within GRID_TOL — for the spectrum, and for a
    // single cycle that crosses the cut-off (a jump: the grid splits at it, or gives way to direct sums)
    let one = count("one", &[0.0, 30.0, 0.0], Residue::Half).unwrap();
    for (what, cy) in [("spectrum", &cycles), ("one cycle at the cut-off", &one)] {
        let (mut worst, mut verified) = (0.0f64, 0.0);
        for i in 0..2001 {
            let la = -0.6 + 1.2 * i as f64 / 2000.0;
            let direct = scaled_damage(cy, &ec3, -20.0, la.exp());
            let (via, e) = grid_damage(cy, &ec3, -20.0, (-0.6, 0.6), la);
            verified = e;
            if direct > 0.0 {
                worst = worst.max((via / direct - 1.0).abs());
            }
        }
        assert!(verified <= GRID_TOL, "{what}: verified {verified}");
        assert!(worst <= 0.01, "{what}: the grid is off by {:.3} %", 100.0 * worst);
    }
}

#[test]
fn the_standard_error_falls_as_one_over_root_n_and_a_seed_repeats() {
    let c = one_train(10.0, 1, 100.0);
    let years = Years { service: 100.0, past: 65.0 };
    let se = |n: usize, seed: u64| {
        bands(&c, &Slope3, years, &McOptions { draws: n, seed, growth: 0.0, load_cov: 0.2, speed_cov: 0.0, speed_verify: 0.0 })
            .service_p50_se
    };
    // the batch estimate of the standard error has a relative error of about 1/√(2·19) = 16 %:
    // the ratio of two is within a factor 1.6 of 1/4 (three such errors)
    let ratio = se(6400, 5) / se(400, 6);
    assert!((0.25 / 1.6..0.25 * 1.6).contains(&ratio), "SE(6400)/SE(400) = {ratio}");
    let opt = McOptions { draws: 500, seed: 9, growth: 0.01, load_cov: 0.2, speed_cov: 0.0, speed_verify: 0.0 };
    assert_eq!(bands(&c, &Slope3, years, &opt), bands(&c, &Slope3, years, &opt));
    // growth lowers the past traffic: ∫₀⁶⁵ 1.01^−t dt = 46.9 of 65 years' worth
    let grown = bands(&c, &Slope3, years, &McOptions { load_cov: 0.0, ..opt });
    let flat = bands(&c, &Slope3, years, &McOptions { load_cov: 0.0, growth: 0.0, ..opt });
    let want = (1.0 - 1.01f64.powf(-65.0)) / 1.01f64.ln() / 65.0;
    assert!((grown.past.p50 / flat.past.p50 - want).abs() < 0.01, "{} against {want}", grown.past.p50 / flat.past.p50);
    assert_eq!(BATCHES, 20);
    assert_eq!(Band::of(&mut [3.0, 1.0, 2.0]).unwrap().p50, 2.0);
}

#[test]
fn bad_settings_are_refused_by_name() {
    let e = |o: McOptions| o.check().unwrap_err().to_string();
    assert!(e(McOptions { draws: 0, ..Default::default() }).starts_with("--draws 0"));
    assert!(e(McOptions { growth: -1.0, ..Default::default() }).starts_with("--growth -1"));
    assert!(e(McOptions { load_cov: -0.1, ..Default::default() }).starts_with("--load-cov -0.1"));
    assert!(McOptions::default().check().is_ok());
}

#[test]
fn the_models_parameters_are_drawn_with_their_posterior_correlations() {
    // one point, one train, no load scatter: the model's two parameters scale the stresses by
    // exp(0.05 u₁ + 0.05 u₂); with the slope-3 curve D = N D₁ exp(0.15 (u₁ + u₂)).
    // Correlation +1: ln D has sd 0.3 (P95/P50 = e^{0.3·1.645}); −1: the effects cancel and only
    // the Poisson counts remain (relative sd 1/√λ = 0.46 %); 0: sd 0.15·√2.
    let c = one_train(2.0, 3, 100.0);
    let years = Years { service: 100.0, past: 65.0 };
    let opt = McOptions { draws: 4000, seed: 3, growth: 0.0, load_cov: 0.0, speed_cov: 0.0, speed_verify: 0.0 };
    let ratio = |rho: f64| {
        let model = vbi_assess::monte_carlo::ModelUncertainty {
            labels: vec!["a".into(), "b".into()],
            h: vec![vec![vec![0.05, 0.05]]],
            corr: vec![vec![1.0, rho], vec![rho, 1.0]],
        };
        let b = bands_with(&c, &Slope3, years, &opt, Some(&model));
        b.past.p95 / b.past.p50
    };
    // the P95 of ln D is estimated to 0.047 of its sd (n = 4000, see above); four of them
    for (rho, sd) in [(1.0, 0.3), (0.0, 0.15 * 2f64.sqrt())] {
        let (got, want) = (ratio(rho).ln(), 1.645 * sd);
        // (+ 0.01: the Poisson counts, 0.0046 sd in ln D, and the checked grid, 0.2 %)
        assert!((got - want).abs() < 4.0 * 0.047 * sd + 0.01, "ρ {rho}: ln(P95/P50) {got} against {want}");
    }
    let poisson = 1.645 / (365.0f64 * 2.0 * 65.0).sqrt();
    assert!((ratio(-1.0).ln() - poisson).abs() < 0.2 * poisson, "ρ −1: only the counts remain");
}
