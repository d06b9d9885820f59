//! What several commands take alike: the protocol, the figure's sources and camera, and the
//! value parsers that check every number where it enters (finite, in its range).

use axiscal::Choice;
use axiscal::experiment::paper;
use axiscal::experiment::simulate::Protocol;
use axiscal::experiment::simulation::ProtocolSpec;
use axiscal::limits;
use axiscal::robot::{Chain, JointCount, PackageFinder, XacroInputs};
use clap::Args;
use clap::builder::{PossibleValue, TypedValueParser};

/// A parser for a library [`Choice`] (estimators, layers, presets, factors), listing its
/// names and descriptions in the help.
pub fn choice<T: Choice + Send + Sync>() -> impl TypedValueParser<Value = T> {
    let values = T::ALL
        .iter()
        .map(|c| PossibleValue::new(c.name()).help(c.description()));
    clap::builder::PossibleValuesParser::new(values)
        .map(|name| T::from_name(&name).expect("clap accepted one of the names"))
}

fn number(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("'{text}' is not a number"))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("{text} is not a finite number"))
    }
}

/// A finite number.
#[cfg(feature = "render")]
pub fn finite(text: &str) -> Result<f64, String> {
    number(text)
}

/// A number above zero.
pub fn positive(text: &str) -> Result<f64, String> {
    match number(text)? {
        v if v > 0.0 => Ok(v),
        v => Err(format!("it must be above 0, not {v}")),
    }
}

/// Zero or more.
pub fn non_negative(text: &str) -> Result<f64, String> {
    match number(text)? {
        v if v >= 0.0 => Ok(v),
        v => Err(format!("it must be 0 or more, not {v}")),
    }
}

/// A probability in [0, 1).
pub fn probability(text: &str) -> Result<f64, String> {
    match number(text)? {
        v if (0.0..1.0).contains(&v) => Ok(v),
        v => Err(format!("it is a probability in [0, 1), not {v}")),
    }
}

/// A joint's scale error as a fraction, within +-10%.
pub fn gain_error(text: &str) -> Result<f64, String> {
    match number(text)? {
        v if v.abs() <= 0.1 => Ok(v),
        v => Err(format!("it is a fraction within -0.1 and 0.1, not {v}")),
    }
}

/// A finite number within `range` (one of [`axiscal::limits`]), in `unit`.
fn within(text: &str, range: std::ops::RangeInclusive<f64>, unit: &str) -> Result<f64, String> {
    match number(text)? {
        v if range.contains(&v) => Ok(v),
        _ => Err(format!(
            "it must be within {} to {} {unit}, not {}",
            range.start(),
            range.end(),
            text.trim()
        )),
    }
}

/// An angle in degrees, within +-[`limits::MAX_ANGLE_DEG`] (beyond ten turns it is not degrees).
pub fn angle_deg(text: &str) -> Result<f64, String> {
    within(text, -limits::MAX_ANGLE_DEG..=limits::MAX_ANGLE_DEG, "deg")
}

/// A non-zero step of a joint, degrees, within +-[`limits::MAX_ANGLE_DEG`].
pub fn step_deg(text: &str) -> Result<f64, String> {
    match angle_deg(text)? {
        v if v != 0.0 => Ok(v),
        _ => Err("it must not be 0".to_string()),
    }
}

/// A length or displacement in mm within the coordinate range, +-[`limits::MAX_COORDINATE_MM`].
pub fn length_mm(text: &str) -> Result<f64, String> {
    within(
        text,
        -limits::MAX_COORDINATE_MM..=limits::MAX_COORDINATE_MM,
        "mm",
    )
}

/// A spread of a length that may be 0 (a simulated error), mm, up to
/// [`limits::MAX_NOISE_MM`].
pub fn noise_mm(text: &str) -> Result<f64, String> {
    within(text, 0.0..=limits::MAX_NOISE_MM, "mm")
}

/// A camera's noise, mm: above 0 and up to [`limits::MAX_NOISE_MM`].
pub fn sigma_mm(text: &str) -> Result<f64, String> {
    match noise_mm(text)? {
        v if v > 0.0 => Ok(v),
        v => Err(format!("it must be above 0, not {v}")),
    }
}

/// A spread of an angle that may be 0 (a simulated error), degrees, up to
/// [`limits::MAX_ANGLE_DEG`].
pub fn spread_deg(text: &str) -> Result<f64, String> {
    within(text, 0.0..=limits::MAX_ANGLE_DEG, "deg")
}

/// A count from 1 to `MAX`, one of the [`axiscal::limits`].
pub fn count<const MAX: usize>(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(0) => Err("it must be at least 1".to_string()),
        Ok(n) if n > MAX => Err(format!("it must be at most {MAX}, not {n}")),
        Ok(n) => Ok(n),
        Err(_) => Err(format!("'{text}' is not a whole number")),
    }
}

/// A vertical field of view in degrees, between 1 and 170.
#[cfg(feature = "render")]
pub fn field_of_view(text: &str) -> Result<f32, String> {
    match number(text)? {
        v if v > 1.0 && v < 170.0 => Ok(v as f32),
        v => Err(format!("it must be between 1 and 170 degrees, not {v}")),
    }
}

/// A scale of the calibrated axes' deviations, within the figure's bounds (the viewer's keys
/// stop at the same ones).
#[cfg(feature = "render")]
pub fn exaggeration(text: &str) -> Result<f64, String> {
    let range = axiscal::figure::EXAGGERATION;
    match number(text)? {
        v if range.contains(&v) => Ok(v),
        v => Err(format!(
            "it must be within {} to {} (1 is true size), not {v}",
            range.start(),
            range.end()
        )),
    }
}

/// Three comma-separated numbers, each checked by `one`.
fn triple_of(text: &str, one: fn(&str) -> Result<f64, String>) -> Result<[f64; 3], String> {
    let values: Vec<f64> = text.split(',').map(one).collect::<Result<_, _>>()?;
    <[f64; 3]>::try_from(values).map_err(|v| format!("it takes three numbers, not {}", v.len()))
}

/// A point X,Y,Z in mm, each within the coordinate range.
pub fn point_mm(text: &str) -> Result<[f64; 3], String> {
    triple_of(text, length_mm)
}

/// Three angles in degrees (roll, pitch, yaw).
pub fn angles_deg(text: &str) -> Result<[f64; 3], String> {
    triple_of(text, angle_deg)
}

/// Three camera noises SX,SY,SZ in mm, each above 0 and up to [`limits::MAX_NOISE_MM`].
pub fn sigmas_mm(text: &str) -> Result<[f64; 3], String> {
    triple_of(text, |one| match number(one)? {
        v if v > 0.0 && v <= limits::MAX_NOISE_MM => Ok(v),
        _ => Err(format!(
            "each sigma must be above 0 and at most {} mm, not {}",
            limits::MAX_NOISE_MM,
            one.trim()
        )),
    })
}

/// Three comma-separated numbers in single precision (camera positions: the renderer's own
/// precision, so that a printed camera reads back to the same one).
#[cfg(feature = "render")]
pub fn triple_f32(text: &str) -> Result<[f32; 3], String> {
    let values: Vec<f32> = text
        .split(',')
        .map(|t| match t.trim().parse::<f32>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(v) => Err(format!("{v} is not a finite number")),
            Err(_) => Err(format!("'{t}' is not a number")),
        })
        .collect::<Result<_, _>>()?;
    <[f32; 3]>::try_from(values).map_err(|v| format!("it takes three numbers, not {}", v.len()))
}

/// A ROS package folder, NAME=DIR (meshes for figures, `$(find NAME)` for xacro models).
pub fn package(text: &str) -> Result<(String, std::path::PathBuf), String> {
    match text.split_once('=') {
        Some((name, dir)) if !name.is_empty() => Ok((name.to_string(), dir.into())),
        _ => Err(format!("it takes NAME=DIR, not '{text}'")),
    }
}

/// A xacro arg as xacro takes it on its command line: `name:=value`.
pub fn xacro_arg(text: &str) -> Result<(String, String), String> {
    match text.split_once(":=") {
        Some((name, value)) if !name.is_empty() => Ok((name.to_string(), value.to_string())),
        _ => Err(format!("it takes name:=value, not '{text}'")),
    }
}

/// How a xacro --model expands, and where ROS packages are: every command that reads a model
/// takes these.
#[derive(Args)]
pub struct XacroArgs {
    /// An arg of a xacro --model, as xacro takes it (repeat for more).
    #[arg(long, value_name = "NAME:=VALUE", value_parser = xacro_arg)]
    pub xacro_arg: Vec<(String, String)>,
    /// Where ROS package NAME is (repeat for more): a xacro --model's $(find NAME) and the
    /// model's package://NAME/... meshes. ROS_PACKAGE_PATH and AMENT_PREFIX_PATH are searched
    /// after these, then the folders around the model.
    #[arg(long, value_name = "NAME=DIR", value_parser = package)]
    pub package_path: Vec<(String, std::path::PathBuf)>,
    /// The link the calibrated chain ends at: every revolute and prismatic joint from the
    /// model's root down to it, numbered from 1 (TIAGo's arm_7_link, not its head). By default
    /// the path with the most revolute joints, ending at the last of them.
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
}

impl XacroArgs {
    pub fn inputs(&self) -> XacroInputs {
        XacroInputs {
            args: self.xacro_arg.clone(),
            packages: PackageFinder::from_env(&self.package_path),
            tip: self.tip.clone(),
        }
    }
}

/// The joint-by-joint protocol, as `plan` and `simulate` take it; the paper's by default.
#[derive(Args)]
pub struct ProtocolArgs {
    /// Joints to turn, one at a time.
    #[arg(long, value_delimiter = ',', default_values_t = paper::JOINTS)]
    pub joints: Vec<u32>,
    /// Home configuration (deg, joint 1 first), one angle per joint of the robot; the
    /// paper's 0,0,0,0,30,0 by default (padded with 0 for a robot with more joints).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = angle_deg)]
    pub home_deg: Option<Vec<f64>>,
    /// Steps per joint.
    #[arg(long, default_value_t = paper::STEPS, value_parser = count::<{ limits::MAX_STEPS }>)]
    pub steps: usize,
    /// Size of each step, degrees.
    #[arg(long, default_value_t = paper::STEP_DEG, allow_hyphen_values = true, value_parser = step_deg)]
    pub step_deg: f64,
}

impl ProtocolArgs {
    /// The protocol as these flags ask for it.
    pub fn spec(&self) -> ProtocolSpec {
        ProtocolSpec {
            joints: self.joints.clone(),
            home_deg: self.home_deg.clone(),
            steps: self.steps,
            step_deg: self.step_deg,
        }
    }

    /// The protocol on `chain`: a `--home-deg` given must have one angle per joint of it.
    pub fn protocol(&self, chain: &Chain) -> Result<Protocol, JointCount> {
        self.spec().on(chain)
    }
}
