//! The estimators axiscal offers, in one registry: their names (as reports, tables and the
//! command line spell them), what each is, the colour plots draw it in, and how to build it.

use super::{Estimator, MlOptions, RotationEstimator};

/// An estimator of the joint axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// The paper's: least squares for Q, polar filtering, mean of the per-pose axes.
    Paper,
    /// The optimal rotation per pose (Kabsch), then the paper's averaging and axis point.
    Kabsch,
    /// One maximum-likelihood fit over all poses and markers of a joint, started from kabsch.
    Ml,
}

impl Method {
    /// Every estimator, in the order tables and plots list them.
    pub const ALL: [Method; 3] = [Method::Paper, Method::Kabsch, Method::Ml];

    /// The name reports record and the command line takes.
    pub fn name(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Kabsch => "kabsch",
            Method::Ml => "ml",
        }
    }

    /// The estimator a name stands for.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }

    /// What the estimator does, in a line.
    pub fn description(self) -> &'static str {
        match self {
            Method::Paper => {
                "the paper's: least squares for Q, polar filtering, mean of the per-pose axes"
            }
            Method::Kabsch => {
                "the optimal rotation per pose (Kabsch), then the paper's averaging and axis point"
            }
            Method::Ml => {
                "one maximum-likelihood fit over all poses and markers of a joint, started from kabsch"
            }
        }
    }

    /// The sRGB colour of this estimator in every plot.
    pub fn colour(self) -> [u8; 3] {
        match self {
            Method::Paper => [214, 96, 77],
            Method::Kabsch => [244, 165, 40],
            Method::Ml => [33, 102, 172],
        }
    }

    /// The estimator itself; `ml` configures the maximum-likelihood fit.
    pub fn estimator(self, ml: MlOptions) -> Estimator {
        match self {
            Method::Paper => Estimator::PerPose(RotationEstimator::LeastSquaresPolar),
            Method::Kabsch => Estimator::PerPose(RotationEstimator::Kabsch),
            Method::Ml => Estimator::MaximumLikelihood(ml),
        }
    }
}

impl crate::Choice for Method {
    const ALL: &'static [Self] = &Method::ALL;
    fn name(self) -> &'static str {
        Method::name(self)
    }
    fn description(self) -> &'static str {
        Method::description(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for m in Method::ALL {
            assert_eq!(Method::from_name(m.name()), Some(m));
        }
        assert_eq!(Method::from_name("svd"), None);
    }
}
