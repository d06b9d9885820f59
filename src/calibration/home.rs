//! The markers' positions at the home configuration, as measured: what the calibrated model
//! moves by the measured axes to predict a marker at any configuration (`validate`). Each
//! joint's pose 0 is the home configuration when the protocol was followed; a joint whose pose
//! 0 is elsewhere was turned from another configuration and is left out, and said so.

use crate::io::measurements::{Measurements, SampleMean};
use crate::solver::AxisEstimate;

use super::report::{HomeMarkerReport, HomeMarkersReport, OtherHomeReport};

/// Pose-0 clouds closer than this (mm) are one home whatever the noise says.
const MIN_HOME_TOLERANCE_MM: f64 = 2.0;
/// ... and beyond this many times the inter-marker distance noise they are not.
const HOME_TOLERANCE_NOISES: f64 = 10.0;

/// The farthest any marker seen in both is between the pose 0 of joints `a` and `b` (index
/// into `measurements.joints`); `None` with no marker in common.
fn distance(measurements: &Measurements, a: usize, b: usize) -> Option<f64> {
    let (pa, pb) = (
        &measurements.joints[a].poses[0],
        &measurements.joints[b].poses[0],
    );
    pa.markers
        .iter()
        .zip(&pb.markers)
        .filter_map(|(x, y)| Some((x.as_ref()?.position - y.as_ref()?.position).norm()))
        .reduce(f64::max)
}

/// The home markers: the mean pose-0 positions of the largest group of joints whose pose 0
/// agree (the first such group when several are as large); `None` without measurements.
pub(super) fn home_markers(
    measurements: &Measurements,
    axes: &[AxisEstimate],
    home_deg: &[f64],
) -> Option<HomeMarkersReport> {
    let noise = axes.iter().map(|a| a.distance_noise_mm).fold(0.0, f64::max);
    let tolerance = MIN_HOME_TOLERANCE_MM.max(HOME_TOLERANCE_NOISES * noise);
    let n = measurements.joints.len();
    let together =
        |a: usize, b: usize| distance(measurements, a, b).is_some_and(|d| d <= tolerance);
    let group: Vec<usize> = (0..n)
        .map(|a| (0..n).filter(|&b| together(a, b)).collect::<Vec<_>>())
        .fold(
            Vec::new(),
            |best, g| if g.len() > best.len() { g } else { best },
        );
    let first = *group.first()?;
    let markers: Vec<HomeMarkerReport> = measurements
        .marker_names
        .iter()
        .enumerate()
        .filter_map(|(m, name)| {
            let mut mean = SampleMean::default();
            for &j in &group {
                if let Some(o) = &measurements.joints[j].poses[0].markers[m] {
                    mean.add_weighted(&o.position, o.effective_samples);
                }
            }
            let o = mean.observation()?;
            Some(HomeMarkerReport {
                marker: name.clone(),
                position: o.position.into(),
                samples: o.effective_samples,
            })
        })
        .collect();
    Some(HomeMarkersReport {
        home_deg: home_deg.to_vec(),
        joints: group
            .iter()
            .map(|&j| measurements.joints[j].joint)
            .collect(),
        other_homes: (0..n)
            .filter(|j| !group.contains(j))
            .map(|j| OtherHomeReport {
                joint: measurements.joints[j].joint,
                distance_mm: distance(measurements, first, j),
            })
            .collect(),
        markers,
    })
}
