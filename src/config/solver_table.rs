//! The `[network]` table: a [`Solver`] written flat, as `solver = "direct" | "cg"` with CG's
//! `tol`, `max_iter` and `precond` (`"block-jacobi" | "two-level"`) beside it (the keys the
//! command line's `--solver`, `--tol` and `--precond` set).
//! Reading it validates the settings.

use crate::estimate::network::{Preconditioner, Solver};
use serde::{Deserialize, Deserializer, Serialize, Serializer, de};

/// The name of a network solver, as a scene and `--solver` write it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum SolverKind {
    /// Sparse Cholesky.
    #[default]
    Direct,
    /// Block-Jacobi conjugate gradients.
    Cg,
}

/// CG's relative residual when none is given.
pub const DEFAULT_TOL: f64 = 1e-10;
/// CG's iteration limit per right-hand side when none is given.
pub const DEFAULT_MAX_ITER: usize = 100_000;

impl Solver {
    /// The solver a kind names, with CG's settings (ignored by the direct solver), validated.
    pub fn from_kind(kind: SolverKind, tol: f64, max_iter: usize) -> crate::Result<Solver> {
        Self::from_kind_with(kind, tol, max_iter, Preconditioner::default())
    }

    /// [`Self::from_kind`] with CG's preconditioner.
    pub fn from_kind_with(
        kind: SolverKind,
        tol: f64,
        max_iter: usize,
        precond: Preconditioner,
    ) -> crate::Result<Solver> {
        let s = match kind {
            SolverKind::Direct => Solver::Direct,
            SolverKind::Cg => Solver::Cg {
                tol,
                max_iter,
                precond,
            },
        };
        validate(&s)?;
        Ok(s)
    }
}

/// Check CG's settings.
pub fn validate(s: &Solver) -> crate::Result<()> {
    match *s {
        Solver::Cg { tol, max_iter, .. } if !(tol > 0.0 && tol < 1.0 && max_iter > 0) => {
            Err(crate::Error::Invalid(format!(
                "network: tol = {tol} and max_iter = {max_iter}: expected 0 < tol < 1 and max_iter > 0"
            )))
        }
        _ => Ok(()),
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SolverTable {
    #[serde(default)]
    solver: SolverKind,
    #[serde(default = "default_tol")]
    tol: f64,
    #[serde(default = "default_max_iter")]
    max_iter: usize,
    #[serde(default)]
    precond: Preconditioner,
}

fn default_tol() -> f64 {
    DEFAULT_TOL
}

fn default_max_iter() -> usize {
    DEFAULT_MAX_ITER
}

/// Write a solver as its table.
pub fn serialize<S: Serializer>(solver: &Solver, s: S) -> Result<S::Ok, S::Error> {
    let t = match *solver {
        Solver::Direct => SolverTable {
            solver: SolverKind::Direct,
            tol: DEFAULT_TOL,
            max_iter: DEFAULT_MAX_ITER,
            precond: Preconditioner::default(),
        },
        Solver::Cg {
            tol,
            max_iter,
            precond,
        } => SolverTable {
            solver: SolverKind::Cg,
            tol,
            max_iter,
            precond,
        },
    };
    t.serialize(s)
}

/// Read a table and validate the solver it names.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Solver, D::Error> {
    let t = SolverTable::deserialize(d)?;
    Solver::from_kind_with(t.solver, t.tol, t.max_iter, t.precond).map_err(de::Error::custom)
}
