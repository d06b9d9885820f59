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
    /// One maximum-likelihood fit of the whole chain: every axis and marker at once.
    Chain,
}

impl Method {
    /// The per-joint estimators, in the order tables, plots and studies list them.
    pub const ALL: [Method; 3] = [Method::Paper, Method::Kabsch, Method::Ml];
    /// Every estimator the command line takes: the per-joint ones and the whole chain.
    pub const CHOICES: [Method; 4] = [Method::Paper, Method::Kabsch, Method::Ml, Method::Chain];

    /// The name reports record and the command line takes.
    pub fn name(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Kabsch => "kabsch",
            Method::Ml => "ml",
            Method::Chain => "chain",
        }
    }

    /// The estimator a name stands for.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::CHOICES.into_iter().find(|m| m.name() == name)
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
            Method::Chain => {
                "one maximum-likelihood fit of the whole chain: every axis and marker at once, markers shared by all sweeps; takes 1 or more markers"
            }
        }
    }

    /// The sRGB colour of this estimator in every plot.
    pub fn colour(self) -> [u8; 3] {
        match self {
            Method::Paper => [214, 96, 77],
            Method::Kabsch => [244, 165, 40],
            Method::Ml => [33, 102, 172],
            Method::Chain => [27, 158, 119],
        }
    }

    /// The estimator itself; `ml` configures the maximum-likelihood fit.
    pub fn estimator(self, ml: MlOptions) -> Estimator {
        match self {
            Method::Paper => Estimator::PerPose(RotationEstimator::LeastSquaresPolar),
            Method::Kabsch => Estimator::PerPose(RotationEstimator::Kabsch),
            Method::Ml => Estimator::MaximumLikelihood(ml),
            Method::Chain => Estimator::Chain(ml),
        }
    }
}

impl crate::Choice for Method {
    const ALL: &'static [Self] = &Method::CHOICES;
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
        for m in Method::CHOICES {
            assert_eq!(Method::from_name(m.name()), Some(m));
        }
        assert_eq!(Method::from_name("svd"), None);
    }
}
