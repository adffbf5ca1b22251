//! The simulated nonlinear quarter-car test rig (rig version v1), the "experiment" of the
//! reproduction of Lauwerys, Swevers & Sas.
//!
//! Reference: `../shared/quartercar/RIG.md` (the spec, section numbers cited throughout) with
//! its parameters `rig.toml` and its reference simulator `rig.py`. With the noise off, this
//! simulator reproduces the reference records `reference_record.csv` (active damper) and
//! `reference_record_passive.csv` to round-off (TARGETS.md §5; `tests/rig_reference.rs`).
//!
//! * [`RigConfig`]: every key of `rig.toml` (SI units), loaded with serde and validated;
//!   `RigConfig::default()` is the shipped `rig.toml`.
//! * [`QuarterCar`], [`ActiveDamper`], [`PassiveDamper`]: the 7-state model of RIG.md §2–§4.
//! * [`Rig::simulate`]: the per-sample algorithm of RIG.md §6 in the modes of §7 ([`Mode`]:
//!   passive, open-loop active, closed loop with a discrete [`robctl_lti::StateSpace`]
//!   controller), with seeded sensor noise ([`Noise`]); the result is a [`RigRecord`], which
//!   writes itself to CSV atomically.
//! * [`record_inputs`]: the deterministic inputs of the reference records (RIG.md §9);
//!   [`road_signal`] and [`iv_signal`]: the excitation recipe of RIG.md §8;
//!   [`passive_sweep`]: RMS body acceleration over a range of passive dampers (RIG.md §7).
//! * [`read_record_csv`] / [`parse_record_csv`]: a record CSV (a real rig's log) back into a
//!   [`RigRecord`], with line-numbered errors.
//! * [`linear_frf`]: the exact frequency response of the linearised rig (RIG.md §10).
//!
//! # Example
//! ```
//! use robctl_quartercar::rig::{record_inputs, Mode, Noise, Rig, RigConfig};
//! let rig = Rig::new(RigConfig::default())?;
//! let inputs = record_inputs(rig.config());
//! let rec = rig.simulate(&inputs.x_a, Mode::OpenLoop { i_ext: Some(&inputs.i_ext) },
//!                        Noise::Off)?;
//! // RIG.md §9: the record's current exceeds ±1 in 5.8 % of the samples.
//! assert!((rec.saturation_fraction() - 0.058).abs() < 0.001);
//! # Ok::<(), robctl_quartercar::Error>(())
//! ```

mod config;
mod csv_in;
mod linear;
mod model;
mod record;
mod signals;
mod sim;
mod sweep;

pub use config::{
    BodyConfig, BushingConfig, DamperConfig, DamperUnitConfig, ExcitationIvConfig, PassiveConfig,
    RecordConfig, RigConfig, RoadConfig, SeedsConfig, SensorsConfig, SimConfig, SpringConfig,
    WheelConfig,
};
pub use csv_in::{parse_record_csv, read_record_csv};
pub use linear::linear_frf;
pub use model::{
    Accelerations, ActiveDamper, DamperLaw, Mechanics, NX, PassiveDamper, QuarterCar, RigState,
};
pub use record::RigRecord;
pub use signals::{
    EXCITATION_FILTER_ORDER, IV_BANDPASS_SOS, ROAD_LOWPASS_SOS, RecordInputs, iv_signal,
    record_inputs, road_signal,
};
pub use sim::{Mode, Noise, Rig};
pub use sweep::{SweepPoint, passive_sweep, passive_sweep_grid};
