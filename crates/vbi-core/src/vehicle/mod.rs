//! Vehicle models: every model is a builder ([`VehicleBuilder`]) of one [`LinearVehicle`] per train.
//!
//! ## Formulation (common to all models)
//! * Vertical, positive **downward**; displacements `u` of the vehicle DOFs (bodies, bogies) are
//!   measured from the static equilibrium on a rigid straight rail.
//! * Wheelsets follow the rail (no loss of contact): the wheelset under axle i moves with the rail,
//!   `z_w,i = zᵢ`, `ż_w,i = vzᵢ`, `z̈_w,i = azᵢ`, where `zᵢ, vzᵢ, azᵢ` are the rail's displacement,
//!   velocity and acceleration at the contact point (velocity and acceleration are the bridge's
//!   nodal/modal ones interpolated at xᵢ, as in the seed §4.4: convective terms v·∂/∂x neglected).
//! * Each contact i has springs `s` (stiffness `kₛ`, damping `cₛ`) from a vehicle point `gₛᵀu` (a
//!   linear combination of DOFs, e.g. a bogie's bounce, or a body's bounce ± a·pitch) to the
//!   wheelset. The force on the rail, positive downward, is
//!
//!   `Fᵢ = Qᵢ − m_w,i azᵢ + Σₛ [kₛ (gₛᵀu − zᵢ) + cₛ (gₛᵀu̇ − vzᵢ)]`
//!
//!   (static axle load `Qᵢ` applied directly; wheel inertia included; seed eq. 4.15).
//! * The vehicle DOFs obey `M ü + C u̇ + K u = Σᵢ Σₛ gₛ (kₛ zᵢ + cₛ vzᵢ)`, where `K` and `C`
//!   contain the contact springs' `kₛ gₛgₛᵀ` and the internal springs. `M` is diagonal.
//!   Every internal spring between points `a` and `b` adds `k (gₐ − g_b)(gₐ − g_b)ᵀ`: `K` and `C`
//!   are symmetric positive semi-definite by construction.
//!
//! ## Models
//! * [`MovingLoad`]: no DOFs, `Fᵢ = Qᵢ`.
//! * [`SprungMass`]: per axle one mass `Qᵢ/g − m_w` on a single spring, the series combination of the
//!   primary (per axle) and the axle's share of the secondary stage; unsprung wheel mass `m_w`.
//! * [`TwoDof`]: per vehicle one rigid body with bounce and pitch, carrying the bogie masses, on the
//!   same series springs at each axle. Pitch inertia `I = m r²`, with the radius of gyration of the
//!   ETR500Y body (Table 8.1: r² = I_y2/M₂).
//! * [`ThreeDof`] (seed §4.2, Fig. 4.1c, eqs. 4.2–4.8): per vehicle a body (bounce) resting on its
//!   bogies (bounce) through the secondary stage, each bogie on its wheelsets through the primary
//!   stage. Generalised: a bogie has 2 or 3 axles (`n·K_V + K_VV` on the bogie diagonal); a lone
//!   wheelset (two-axle wagons) is hung from the body by the primary stage alone; a shared
//!   (articulation) bogie carries two bodies, each through half its secondary stage. For a 4-axle
//!   car this is exactly eq. 4.3: bogie `2K_V + K_VV`, body `2K_VV`, coupling `−K_VV`.
//!
//! Body mass: when the train gives it (ETR500Y) it is used; otherwise it is the vehicle's share of
//! `ΣQ/g` less its bogies and wheelsets, so that the static axle loads and the masses agree.
//! Suspension data (seed Table 7.2, per axle / per bogie) per vehicle kind from [`Suspensions`]:
//! by default the ETR500Y locomotive and car data and a typical freight wagon; a vehicle data file
//! gives others.
//!
//! ## Where things are
//! [`data`] (vehicle data per kind, files), [`contact`] (springs to the wheelsets), [`linear`]
//! ([`LinearVehicle`]), [`coupling`] (the FMU's [`FlatCoupling`]), [`model`] (the
//! [`VehicleBuilder`] trait and the shared builder), [`planar`] (the four planar models); the
//! 27-DOF one is `crate::vehicle3d`.
pub mod contact;
pub mod coupling;
pub mod data;
pub mod linear;
pub mod model;
pub mod planar;

pub use contact::{Contact, ContactSpring, VERTICAL};
pub use coupling::FlatCoupling;
pub use data::{LateralData, SuspensionData, Suspensions};
pub use linear::LinearVehicle;
pub use model::{BuildDefault, VehicleBuilder};
pub use planar::{MovingLoad, SprungMass, ThreeDof, TwoDof};

use crate::error::Result;

/// The vehicle models by name (`moving-load`, `sprung-mass`, `2dof`, `3dof`, `27dof`), as used in
/// files, scenario tables and on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum VehicleModelKind {
    /// [`MovingLoad`].
    #[serde(rename = "moving-load", alias = "ml")]
    #[cfg_attr(feature = "clap", value(name = "moving-load", alias = "ml"))]
    MovingLoad,
    /// [`SprungMass`].
    #[serde(rename = "sprung-mass", alias = "1dof")]
    #[cfg_attr(feature = "clap", value(name = "sprung-mass", alias = "1dof"))]
    SprungMass,
    /// [`TwoDof`].
    #[serde(rename = "2dof")]
    #[cfg_attr(feature = "clap", value(name = "2dof"))]
    TwoDof,
    /// [`ThreeDof`].
    #[serde(rename = "3dof")]
    #[cfg_attr(feature = "clap", value(name = "3dof"))]
    ThreeDof,
    /// [`crate::vehicle3d::Spatial`]: the 27-DOF car in 3D (lateral, roll and yaw too).
    #[serde(rename = "27dof", alias = "3d")]
    #[cfg_attr(feature = "clap", value(name = "27dof", alias = "3d"))]
    Spatial,
}

impl VehicleModelKind {
    /// Every kind, in order of growing detail.
    pub const ALL: [Self; 5] = [Self::MovingLoad, Self::SprungMass, Self::TwoDof, Self::ThreeDof, Self::Spatial];

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::MovingLoad => "moving-load",
            Self::SprungMass => "sprung-mass",
            Self::TwoDof => "2dof",
            Self::ThreeDof => "3dof",
            Self::Spatial => "27dof",
        }
    }

    /// The model.
    pub fn model(self) -> Box<dyn VehicleBuilder> {
        match self {
            Self::MovingLoad => Box::new(MovingLoad),
            Self::SprungMass => Box::new(SprungMass),
            Self::TwoDof => Box::new(TwoDof),
            Self::ThreeDof => Box::new(ThreeDof),
            Self::Spatial => Box::new(crate::vehicle3d::Spatial),
        }
    }
}

impl std::fmt::Display for VehicleModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for VehicleModelKind {
    type Err = crate::CoreError;
    fn from_str(name: &str) -> Result<Self> {
        match name {
            "moving-load" | "ml" => Ok(Self::MovingLoad),
            "sprung-mass" | "1dof" => Ok(Self::SprungMass),
            "2dof" => Ok(Self::TwoDof),
            "3dof" => Ok(Self::ThreeDof),
            "27dof" | "3d" => Ok(Self::Spatial),
            _ => Err(crate::CoreError::Unknown {
                kind: "vehicle model".into(),
                name: name.into(),
                known: Self::ALL.map(Self::name).join(", "),
            }),
        }
    }
}

/// The model by name (see [`VehicleModelKind`]).
pub fn model_by_name(name: &str) -> Result<Box<dyn VehicleBuilder>> {
    Ok(name.parse::<VehicleModelKind>()?.model())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::Train;
    use crate::G;
    use nalgebra::DMatrix;

    fn sym_psd(a: &DMatrix<f64>) {
        assert!((a - a.transpose()).amax() <= 1e-9 * a.amax().max(1.0));
        let e = a.clone().symmetric_eigen();
        let scale = a.amax().max(1.0);
        assert!(e.eigenvalues.iter().all(|l| *l >= -1e-9 * scale), "eigenvalues {:?}", e.eigenvalues);
    }

    #[test]
    fn flat_coupling_equals_the_nested_form() {
        // same terms, summed in another order: equal to round-off (relative to the largest term)
        for name in Train::catalogue_names() {
            let t = Train::catalogue(&name).unwrap();
            for m in [&MovingLoad as &dyn VehicleBuilder, &SprungMass, &TwoDof, &ThreeDof] {
                let v = m.build(&t, &Suspensions::default()).unwrap();
                let f = FlatCoupling::new(&v);
                let (n, na) = (v.n_dof(), v.contacts.len());
                assert_eq!(f.n_contacts(), na);
                // arbitrary, distinct values
                let z: Vec<f64> = (0..na).map(|i| 1e-3 * ((i * 7 % 11) as f64 - 5.0)).collect();
                let vz: Vec<f64> = (0..na).map(|i| 1e-2 * ((i * 5 % 13) as f64 - 6.0)).collect();
                let az: Vec<f64> = (0..na).map(|i| 0.1 * ((i * 3 % 7) as f64 - 3.0)).collect();
                let u: Vec<f64> = (0..n).map(|d| 1e-3 * ((d * 3 % 17) as f64 - 8.0)).collect();
                let ud: Vec<f64> = (0..n).map(|d| 1e-2 * ((d * 11 % 19) as f64 - 9.0)).collect();
                let (mut p1, mut p2) = (vec![0.0; n], vec![1.0; n]);
                v.rhs(&z, &vz, &mut p1);
                f.rhs(&z, &vz, &mut p2);
                let scale = p1.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                for d in 0..n {
                    assert!((p1[d] - p2[d]).abs() <= 1e-14 * scale, "{name} {} dof {d}: {} vs {}", m.name(), p1[d], p2[d]);
                }
                let mut fz = vec![0.0; na];
                f.contact_forces(&u, &ud, &z, &vz, &az, &mut fz);
                for i in 0..na {
                    let a = v.contact_force(i, &u, &ud, z[i], vz[i], az[i]);
                    assert!(
                        (a - fz[i]).abs() <= 1e-14 * v.contacts[i].static_load.max(1.0),
                        "{name} {} contact {i}: {a} vs {}",
                        m.name(),
                        fz[i]
                    );
                }
            }
        }
    }

    #[test]
    fn three_dof_car_is_eq_4_3() {
        let t = Train::catalogue("etr500y").unwrap();
        let v = ThreeDof.build(&t, &Suspensions::default()).unwrap();
        assert_eq!(v.n_dof(), 30);
        let (kv, kvv) = (SuspensionData::ETR500Y_LOCOMOTIVE.kp, SuspensionData::ETR500Y_LOCOMOTIVE.ks);
        // dof 0 = body of car 1; bogies follow the 10 bodies
        let body = v.body_dofs[0].unwrap();
        let bogie = v.dof_names.iter().position(|n| n == "car[1].bogie[1]").unwrap();
        assert!((v.k[(body, body)] - 2.0 * kvv).abs() < 1e-6);
        assert!((v.k[(bogie, bogie)] - (2.0 * kv + kvv)).abs() < 1e-6);
        assert!((v.k[(bogie, body)] + kvv).abs() < 1e-6);
        assert!((v.m[(body, body)] - 55976.0).abs() < 1e-9);
    }

    #[test]
    fn matrices_symmetric_psd_and_rigid_body_modes() {
        for name in Train::catalogue_names() {
            let t = Train::catalogue(&name).unwrap();
            for model in [&ThreeDof as &dyn VehicleBuilder, &TwoDof, &SprungMass] {
                let v = model.build(&t, &Suspensions::default()).unwrap_or_else(|e| panic!("{name}/{}: {e}", model.name()));
                sym_psd(&v.k);
                sym_psd(&v.c);
                assert!(v.m.diagonal().iter().all(|m| *m > 0.0));
                // lifted off the rail: rigid translation (every DOF and wheelset moves by 1) is free
                let kf = v.free_free_stiffness();
                let n = v.n_dof();
                let ones =
                    nalgebra::DVector::from_fn(kf.nrows(), |i, _| if i < n && v.dof_names[i].ends_with("pitch") { 0.0 } else { 1.0 });
                assert!((&kf * &ones).amax() < 1e-6 * kf.amax(), "{name}/{}", model.name());
                sym_psd(&kf);
                // on the rail: positive definite (grounded through the contact springs)
                assert!(v.k.clone().cholesky().is_some(), "{name}/{} K not PD on rail", model.name());
            }
        }
    }

    #[test]
    fn static_axle_loads_on_rigid_rail() {
        let t = Train::catalogue("ec1-5").unwrap();
        let v = ThreeDof.build(&t, &Suspensions::default()).unwrap();
        let z = vec![0.0; v.n_dof()];
        for i in 0..v.contacts.len() {
            assert_eq!(v.contact_force(i, &z, &z, 0.0, 0.0, 0.0), t.axles[i].load);
        }
        // mass balance: vehicle masses + wheelsets = ΣQ/g
        let total: f64 = v.m.diagonal().sum() + v.contacts.iter().map(|c| c.wheel_mass).sum::<f64>();
        assert!((total - t.total_load() / G).abs() < 1e-6 * total);
    }
}
