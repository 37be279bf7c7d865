//! Size distributions of generated packings: monodisperse, the 50:50 bidisperse mixture at
//! diameter ratio 1:1.4 of the jamming literature, or any discrete distribution of diameters.

use crate::error::{Error, Result};
use serde::Serialize;

/// A discrete size distribution; each species is one particle type (1, 2, ... in order).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Sizes {
    /// Every diameter 1.
    Mono,
    /// Half the particles of diameter 1, half of 1.4 (O'Hern et al. 2003).
    Bidisperse,
    /// `(diameter, number fraction)` per species; fractions sum to 1.
    Species(Vec<(f64, f64)>),
}

impl std::str::FromStr for Sizes {
    type Err = Error;
    /// `mono`, `bi`, or `D:F,D:F,...` (diameter : number fraction, fractions summing to 1).
    fn from_str(s: &str) -> Result<Sizes> {
        match s.trim() {
            "mono" | "monodisperse" => return Ok(Sizes::Mono),
            "bi" | "bidisperse" => return Ok(Sizes::Bidisperse),
            _ => {}
        }
        let bad = |part: &str| {
            Error::Invalid(format!(
                "sizes `{s}`: `{part}` is not DIAMETER:FRACTION (e.g. 1:0.5,1.4:0.5), mono or bi"
            ))
        };
        let mut species = Vec::new();
        for part in s.split(',') {
            let (d, f) = part.split_once(':').ok_or_else(|| bad(part))?;
            let d: f64 = d.trim().parse().map_err(|_| bad(part))?;
            let f: f64 = f.trim().parse().map_err(|_| bad(part))?;
            if !(d > 0.0 && d.is_finite() && f > 0.0 && f <= 1.0) {
                return Err(bad(part));
            }
            species.push((d, f));
        }
        let total: f64 = species.iter().map(|x| x.1).sum();
        if (total - 1.0).abs() > 1e-9 {
            return Err(Error::Invalid(format!(
                "sizes `{s}`: the number fractions sum to {total}, not 1"
            )));
        }
        Ok(Sizes::Species(species))
    }
}

impl Sizes {
    fn species(&self) -> Vec<(f64, f64)> {
        match self {
            Sizes::Mono => vec![(1.0, 1.0)],
            Sizes::Bidisperse => vec![(1.0, 0.5), (1.4, 0.5)],
            Sizes::Species(v) => v.clone(),
        }
    }

    /// How many particles of each species among `n`: the fractions rounded by largest
    /// remainder, so the counts sum to `n`.
    fn counts(&self, n: usize) -> Vec<usize> {
        let sp = self.species();
        let exact: Vec<f64> = sp.iter().map(|(_, f)| f * n as f64).collect();
        let mut counts: Vec<usize> = exact.iter().map(|x| x.floor() as usize).collect();
        let mut order: Vec<usize> = (0..sp.len()).collect();
        // Largest remainder first; ties to the first species, so the split is reproducible.
        order.sort_by(|&a, &b| {
            let (ra, rb) = (exact[a] - exact[a].floor(), exact[b] - exact[b].floor());
            rb.total_cmp(&ra).then(a.cmp(&b))
        });
        let missing = n - counts.iter().sum::<usize>();
        for &k in order.iter().take(missing) {
            counts[k] += 1;
        }
        counts
    }

    /// Radii of `n` particles, species after species.
    pub fn radii(&self, n: usize) -> Result<Vec<f64>> {
        let sp = self.species();
        let mut r = Vec::with_capacity(n);
        for (k, c) in self.counts(n).into_iter().enumerate() {
            r.extend(std::iter::repeat_n(0.5 * sp[k].0, c));
        }
        if r.len() != n {
            return Err(Error::Invalid(format!("sizes {self:?}: no split of {n}")));
        }
        Ok(r)
    }

    /// Types (1-based species index) of `n` particles, in the order of [`Sizes::radii`].
    pub fn types(&self, n: usize) -> Vec<u32> {
        let mut t = Vec::with_capacity(n);
        for (k, c) in self.counts(n).into_iter().enumerate() {
            t.extend(std::iter::repeat_n(k as u32 + 1, c));
        }
        t
    }

    /// Number-mean diameter of the distribution.
    pub fn mean_diameter(&self) -> f64 {
        self.species().iter().map(|(d, f)| d * f).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_sum_to_n_and_follow_the_fractions() {
        let s: Sizes = "1:0.3,2:0.3,3:0.4".parse().unwrap();
        let c = s.counts(10);
        assert_eq!(c, vec![3, 3, 4]);
        let c = s.counts(11);
        assert_eq!(c.iter().sum::<usize>(), 11);
        assert_eq!(Sizes::Bidisperse.counts(7), vec![4, 3]);
        assert!((Sizes::Bidisperse.mean_diameter() - 1.2).abs() < 1e-15);
    }

    #[test]
    fn bad_distributions_are_refused() {
        assert!("1:0.5".parse::<Sizes>().is_err());
        assert!("1:0.5,x:0.5".parse::<Sizes>().is_err());
        assert!("-1:0.5,1:0.5".parse::<Sizes>().is_err());
    }
}
