//! The train library: multi-body trains (sequences of 10-DOF cars) and the EN 1991-2
//! HSLM-A force trains. Parameters and sources: `docs/trains.md`.

use serde::{Deserialize, Serialize};

use crate::vehicle::Car;

/// A library train in a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrainSpec {
    /// Library name (`btcs trains` lists them): `ice3`, `crh`, `shinkansen-300`,
    /// `perspective`, `hslm-a1` … `hslm-a10`.
    pub name: String,
    /// x of the leading wheel at t = 0, m.
    #[serde(default)]
    pub start: f64,
    /// Beam the train runs on; default the first (`rail` with a track).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beam: Option<String>,
    /// Use only the first `cars` cars of a multi-body train.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cars: Option<usize>,
}

/// How a library train is modelled.
#[derive(Debug, Clone)]
pub enum TrainModel {
    /// Cars with their own DOFs; `(car, distance of its leading wheel behind the train's)`.
    Cars(Vec<(Car, f64)>),
    /// Moving axle forces: axle load (N, per axle, both rails) and axle positions behind the
    /// leading axle (m).
    Forces {
        /// Axle load, N.
        axle_load: f64,
        /// Axle positions behind the leading axle, m.
        axles: Vec<f64>,
    },
}

/// A train of the library.
#[derive(Debug, Clone)]
pub struct TrainDef {
    /// Name to select it (`crh`, `hslm-a1`, …).
    pub name: String,
    /// One line.
    pub description: String,
    /// Its model.
    pub model: TrainModel,
}

impl TrainDef {
    /// Number of cars (coaches and power cars for HSLM).
    pub fn cars(&self) -> usize {
        match &self.model {
            TrainModel::Cars(c) => c.len(),
            TrainModel::Forces { axles, .. } => (axles.len() - 8) / 2 - 1, // N + 3 bogies: N coaches + 2 power cars
        }
    }
    /// Axle positions behind the leading axle, m.
    pub fn axles(&self) -> Vec<f64> {
        match &self.model {
            TrainModel::Cars(cars) => {
                let mut v = Vec::new();
                for (car, off) in cars {
                    let (lc, lt) = (car.bogie_distance, car.axle_base);
                    v.extend([0.0, lt, lc, lc + lt].map(|a| off + a));
                }
                v
            }
            TrainModel::Forces { axles, .. } => axles.clone(),
        }
    }
    /// The load of each axle of [`TrainDef::axles`], in the same order, N (both rails).
    pub fn load_per_axle(&self) -> Vec<f64> {
        match &self.model {
            // `axles` lists four per car, the car's load on each.
            TrainModel::Cars(_) => self.axle_loads().into_iter().flat_map(|l| [l; 4]).collect(),
            TrainModel::Forces { axle_load, axles } => vec![*axle_load; axles.len()],
        }
    }

    /// Axle loads, N (both rails): one per car, or one for a train of forces.
    pub fn axle_loads(&self) -> Vec<f64> {
        match &self.model {
            TrainModel::Cars(cars) => cars
                .iter()
                .map(|(c, _)| 9.81 * (c.body_mass + 2.0 * c.bogie_mass + 4.0 * c.wheelset_mass) / 4.0)
                .collect(),
            TrainModel::Forces { axle_load, .. } => vec![*axle_load],
        }
    }
}

fn ice3() -> Car {
    Car {
        body_mass: 47_800.0,
        body_pitch_inertia: 1.958e6,
        bogie_mass: 3_500.0,
        bogie_pitch_inertia: 1_715.0,
        wheelset_mass: 1_800.0,
        primary_stiffness: 2.4e6,
        primary_damping: 2.0e4,
        secondary_stiffness: 0.7e6,
        secondary_damping: 4.0e4,
        bogie_distance: 17.375,
        axle_base: 2.5,
    }
}

fn crh_trailer() -> Car {
    Car {
        body_mass: 44_000.0,
        body_pitch_inertia: 2.7e6,
        bogie_mass: 2_400.0,
        bogie_pitch_inertia: 2.2e3,
        wheelset_mass: 2_400.0,
        primary_stiffness: 1.4e6,
        primary_damping: 8.0e4,
        secondary_stiffness: 0.6e6,
        secondary_damping: 8.0e4,
        bogie_distance: 17.375,
        axle_base: 2.5,
    }
}

fn crh_motor() -> Car {
    Car {
        body_mass: 48_000.0,
        bogie_mass: 3_200.0,
        bogie_pitch_inertia: 7.2e3,
        primary_stiffness: 2.08e6,
        primary_damping: 6.0e4,
        secondary_stiffness: 0.8e6,
        secondary_damping: 9.0e4,
        ..crh_trailer()
    }
}

fn shinkansen_300() -> Car {
    Car {
        body_mass: 41_750.0,
        body_pitch_inertia: 2.08e6,
        bogie_mass: 3_040.0,
        bogie_pitch_inertia: 3_930.0,
        wheelset_mass: 1_780.0,
        primary_stiffness: 1.18e6,
        primary_damping: 3.92e4,
        secondary_stiffness: 0.53e6,
        secondary_damping: 9.02e4,
        bogie_distance: 17.5,
        axle_base: 2.5,
    }
}

/// The reference paper's heavier "perspective" train: the CRH motor car with its body made heavier so
/// that the axle load is 17 t (body 52 000 kg, pitch inertia scaled with the mass).
fn perspective() -> Car {
    let m = crh_motor();
    let body = 4.0 * 17_000.0 - 2.0 * m.bogie_mass - 4.0 * m.wheelset_mass;
    Car { body_mass: body, body_pitch_inertia: m.body_pitch_inertia * body / m.body_mass, ..m }
}

/// Cars spaced `length` apart: the leading wheel of car k is k·length behind the train's.
fn cars(list: Vec<Car>, length: f64) -> TrainModel {
    TrainModel::Cars(list.into_iter().enumerate().map(|(k, c)| (c, k as f64 * length)).collect())
}

/// EN 1991-2 Annex E HSLM-A axle positions (`../shared` reference rule; A1: 50 axles,
/// 397.525 m).
pub fn hslm_a_axles(coaches: usize, coach_length: f64, bogie_axle: f64) -> Vec<f64> {
    let (big_d, d) = (coach_length, bogie_axle);
    let mut axles = vec![0.0, 3.0, 14.0, 17.0];
    let mut centres = vec![20.525 + d / 2.0];
    centres.push(centres[0] + big_d - 1.7625 - d / 2.0);
    for _ in 0..coaches {
        let last = *centres.last().expect("non-empty");
        centres.push(last + big_d);
    }
    let last = *centres.last().expect("non-empty");
    centres.push(last + big_d - 1.7625 - d / 2.0);
    for c in &centres {
        axles.extend([c - d / 2.0, c + d / 2.0]);
    }
    let rear = axles.last().copied().unwrap_or(0.0) + 3.525;
    axles.extend([0.0, 3.0, 14.0, 17.0].map(|a| rear + a));
    axles
}

/// Every train of the library.
pub fn library() -> Vec<TrainDef> {
    let mut v = vec![
        TrainDef {
            name: "ice3".into(),
            description: "ICE3 / AVE S103-like, 8 intermediate coaches (Goicolea 2014)".into(),
            model: cars(vec![ice3(); 8], 24.775),
        },
        TrainDef {
            name: "crh".into(),
            description: "CRH-type (CRH380-like), 8 cars M-T-M-T-T-M-T-M (Shock Vib. 2014, art. 304219)"
                .into(),
            model: cars(
                [true, false, true, false, false, true, false, true]
                    .iter()
                    .map(|&m| if m { crh_motor() } else { crh_trailer() })
                    .collect(),
                25.0,
            ),
        },
        TrainDef {
            name: "shinkansen-300".into(),
            description: "Shinkansen 300 series, 8 cars (Wu & Yang 2003)".into(),
            model: cars(vec![shinkansen_300(); 8], 25.0),
        },
        TrainDef {
            name: "perspective".into(),
            description: "heavy 'perspective' high-speed train: CRH motor cars at 17 t axle load, 8 cars"
                .into(),
            model: cars(vec![perspective(); 8], 25.0),
        },
    ];
    // EN 1991-2 Table E.1: (N coaches, D, d, P kN).
    let hslm = [
        (18, 18.0, 2.0, 170.0),
        (17, 19.0, 3.5, 200.0),
        (16, 20.0, 2.0, 180.0),
        (15, 21.0, 3.0, 190.0),
        (14, 22.0, 2.0, 170.0),
        (13, 23.0, 2.0, 180.0),
        (13, 24.0, 2.0, 190.0),
        (12, 25.0, 2.5, 190.0),
        (11, 26.0, 2.0, 210.0),
        (11, 27.0, 2.0, 210.0),
    ];
    for (i, &(n, big_d, d, p)) in hslm.iter().enumerate() {
        v.push(TrainDef {
            name: format!("hslm-a{}", i + 1),
            description: format!(
                "EN 1991-2 HSLM-A{}: {n} coaches of {big_d} m, bogie axles {d} m, {p} kN",
                i + 1
            ),
            model: TrainModel::Forces { axle_load: p * 1e3, axles: hslm_a_axles(n, big_d, d) },
        });
    }
    v
}

/// The library train named `name`.
pub fn find(name: &str) -> Option<TrainDef> {
    library().into_iter().find(|t| t.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_axle_has_its_load() {
        for t in library() {
            assert_eq!(t.load_per_axle().len(), t.axles().len(), "{}", t.name);
        }
    }

    #[test]
    fn hslm_a1_has_50_axles_over_397_525_m() {
        let a = hslm_a_axles(18, 18.0, 2.0);
        assert_eq!(a.len(), 50);
        assert!((a.last().unwrap() - 397.525).abs() < 1e-9, "{}", a.last().unwrap());
        assert!(a.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn perspective_axle_load_is_17_t() {
        let t = find("perspective").unwrap();
        assert!((t.axle_loads()[0] / 9.81 - 17_000.0).abs() < 1e-6);
    }
}
