//! Which contacts the flexibility estimates (best fit, eqn 30; piece-wise, eqn 32) use. A
//! flexibility sum adds `1/k` per contact, so one contact of near-zero stiffness (a Hertz
//! contact at a grazing overlap) can dominate it; these estimates also put every contact into
//! the fabrics that weight the sum. Two rules, applied the same way to both estimates by
//! building one selected contact list ([`select`]) that both read:
//! - a contact with `kn = 0` carries nothing: it leaves the fabrics and the sums (always);
//! - a contact with `0 < kn < floor · median(kn)` is handled by the named [`SoftPolicy`]
//!   (default [`SoftPolicy::DEFAULT`]; `docs/soft-contacts.md` says why).
//!
//! The Voigt sum (a stiffness sum) needs neither rule: a soft contact adds little there.

use super::FrameView;
use crate::chunked;
use crate::closed_form::ContactSetStats;
use crate::contact::Contact;
use crate::error::{Error, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// What to do with a contact whose normal stiffness is positive but below a floor relative to
/// the median normal stiffness of the contacts with `kn > 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SoftPolicy {
    /// Use every contact with `kn > 0` as it is.
    Keep,
    /// Leave contacts with `kn < floor · median` out of the fabrics and the sums, like
    /// contacts with `kn = 0`.
    Drop(f64),
    /// Raise `kn` of contacts below `floor · median` to `floor · median`, and their `ks` in
    /// proportion (the contact's own `ks/kn` is kept).
    Clamp(f64),
}

impl SoftPolicy {
    /// The default: drop contacts below `1e-3` of the median normal stiffness.
    pub const DEFAULT: SoftPolicy = SoftPolicy::Drop(1e-3);

    /// The floor relative to the median, if the policy has one.
    pub fn floor(&self) -> Option<f64> {
        match self {
            SoftPolicy::Keep => None,
            SoftPolicy::Drop(f) | SoftPolicy::Clamp(f) => Some(*f),
        }
    }
}

impl Default for SoftPolicy {
    fn default() -> Self {
        SoftPolicy::DEFAULT
    }
}

impl std::str::FromStr for SoftPolicy {
    type Err = Error;
    /// `keep`, `drop:FLOOR` or `clamp:FLOOR` with `0 < FLOOR < 1`.
    fn from_str(s: &str) -> Result<SoftPolicy> {
        if s == "keep" {
            return Ok(SoftPolicy::Keep);
        }
        let bad = || {
            Error::Invalid(format!(
                "soft-contact policy `{s}`: expected keep, drop:FLOOR or clamp:FLOOR with 0 < FLOOR < 1 (a fraction of the median kn)"
            ))
        };
        let (kind, value) = s.split_once(':').ok_or_else(bad)?;
        let f: f64 = value.parse().map_err(|_| bad())?;
        if !(f > 0.0 && f < 1.0) {
            return Err(bad());
        }
        match kind {
            "drop" => Ok(SoftPolicy::Drop(f)),
            "clamp" => Ok(SoftPolicy::Clamp(f)),
            _ => Err(bad()),
        }
    }
}

impl std::fmt::Display for SoftPolicy {
    /// The form [`FromStr`](std::str::FromStr) reads.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SoftPolicy::Keep => f.write_str("keep"),
            SoftPolicy::Drop(x) => write!(f, "drop:{x:e}"),
            SoftPolicy::Clamp(x) => write!(f, "clamp:{x:e}"),
        }
    }
}

/// What the selection did, counted: reported with each estimate that used it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactUse {
    /// Contacts in the estimate's sums.
    pub used: usize,
    /// Contacts left out because `kn = 0`.
    pub zero_stiffness: usize,
    /// The soft-contact policy (`None` for estimates it does not apply to).
    pub policy: Option<SoftPolicy>,
    /// Median `kn` over the contacts with `kn > 0` (0 if there are none).
    pub kn_median: f64,
    /// The absolute floor `floor · median` (0 without a floor).
    pub kn_floor: f64,
    /// Contacts below the floor: dropped or clamped, as the policy says.
    pub below_floor: usize,
    /// The smallest `kn / median` among the contacts used before clamping (1 if none).
    pub min_relative_kn: f64,
    /// The statistics of the set used, for the closed forms (`None`: the set is empty, and no
    /// closed form is defined).
    pub stats: Option<ContactSetStats>,
}

/// The contact list an estimate uses, with its stiffnesses (borrowed when nothing changed).
pub struct Selected<'a> {
    /// The contacts.
    pub contacts: Cow<'a, [Contact]>,
    /// Normal stiffness per selected contact.
    pub kn: Cow<'a, [f64]>,
    /// Tangential stiffness per selected contact.
    pub ks: Cow<'a, [f64]>,
    /// What was done.
    pub report: ContactUse,
}

impl Selected<'_> {
    /// The network the estimate sees: `base` with the selected contacts.
    pub fn network<'b>(&'b self, base: &FrameView<'b>) -> FrameView<'b> {
        FrameView {
            contacts: &self.contacts,
            kn: &self.kn,
            ks: &self.ks,
            ..*base
        }
    }
}

/// The median of the positive values (0 if none). The positives are gathered on every core;
/// a set whose positive values are all equal (one linear law) needs no selection.
pub fn positive_median(v: &[f64]) -> f64 {
    let (lo, hi) = chunked::reduce(
        v,
        || (f64::INFINITY, f64::NEG_INFINITY),
        |(lo, hi), k| {
            if *k > 0.0 {
                (lo.min(*k), hi.max(*k))
            } else {
                (lo, hi)
            }
        },
        |a, b| (a.0.min(b.0), a.1.max(b.1)),
    );
    if lo > hi {
        return 0.0;
    }
    if lo == hi {
        return lo;
    }
    let mut p: Vec<f64> = v.par_iter().copied().filter(|k| *k > 0.0).collect();
    let mid = p.len() / 2;
    let (_, m, _) = p.select_nth_unstable_by(mid, f64::total_cmp);
    *m
}

/// The contacts of `net` that the flexibility estimates use under `policy` (see the module
/// docs); `None` applies only the `kn = 0` rule, as the Voigt estimate reports it.
pub fn select<'a>(net: &FrameView<'a>, radii: &[f64], policy: Option<SoftPolicy>) -> Selected<'a> {
    select_at(net, radii, policy, positive_median(net.kn), None)
}

/// The two selections every analysis makes, at the cost of one: every contact under the
/// `kn = 0` rule alone (what Voigt and the network report) and the flexibility estimates'
/// under `policy`. The median is found once, and the statistics of the contact set once
/// when both selections keep every contact (the common case).
pub fn select_both<'a>(
    net: &FrameView<'a>,
    radii: &[f64],
    policy: SoftPolicy,
) -> (Selected<'a>, Selected<'a>) {
    let median = positive_median(net.kn);
    let all = select_at(net, radii, None, median, None);
    let known = matches!(all.contacts, Cow::Borrowed(_)).then_some(all.report.stats);
    let flex = select_at(net, radii, Some(policy), median, known);
    (all, flex)
}

/// [`select`] with the median given; `known`: the statistics of the whole set of `net`, if
/// already computed.
fn select_at<'a>(
    net: &FrameView<'a>,
    radii: &[f64],
    policy: Option<SoftPolicy>,
    median: f64,
    known: Option<Option<ContactSetStats>>,
) -> Selected<'a> {
    let floor = policy.and_then(|p| p.floor()).map_or(0.0, |f| f * median);
    let below = |k: f64| k > 0.0 && k < floor;
    let dropping = matches!(policy, Some(SoftPolicy::Drop(_)));
    // One pass on every core: the zero and soft counts and the smallest relative stiffness
    // used (counts and a minimum do not depend on the order).
    let (zero, n_below, min_relative_kn) = chunked::reduce(
        net.kn,
        || (0usize, 0usize, 1.0f64),
        |(z, b, m), &k| {
            let m = if k > 0.0 && !(dropping && below(k)) {
                m.min(k / median)
            } else {
                m
            };
            (z + usize::from(k == 0.0), b + usize::from(below(k)), m)
        },
        |x, y| (x.0 + y.0, x.1 + y.1, x.2.min(y.2)),
    );
    let mut report = ContactUse {
        used: net.contacts.len() - zero,
        zero_stiffness: zero,
        policy,
        kn_median: median,
        kn_floor: floor,
        below_floor: n_below,
        min_relative_kn,
        stats: None,
    };
    let clamping = matches!(policy, Some(SoftPolicy::Clamp(_)));
    if zero == 0 && (n_below == 0 || !(dropping || clamping)) {
        report.stats =
            known.unwrap_or_else(|| ContactSetStats::of(net.contacts, net.kn, net.ks, radii));
        return Selected {
            contacts: Cow::Borrowed(net.contacts),
            kn: Cow::Borrowed(net.kn),
            ks: Cow::Borrowed(net.ks),
            report,
        };
    }
    let mut contacts = Vec::with_capacity(net.contacts.len());
    let (mut kn, mut ks) = (Vec::new(), Vec::new());
    for ((c, &n), &s) in net.contacts.iter().zip(net.kn).zip(net.ks) {
        if n == 0.0 || (dropping && below(n)) {
            continue;
        }
        let scale = if clamping && below(n) { floor / n } else { 1.0 };
        contacts.push(*c);
        kn.push(n * scale);
        ks.push(s * scale);
    }
    report.used = contacts.len();
    report.stats = ContactSetStats::of(&contacts, &kn, &ks, radii);
    Selected {
        contacts: Cow::Owned(contacts),
        kn: Cow::Owned(kn),
        ks: Cow::Owned(ks),
        report,
    }
}

/// The report's sentence on what the soft-contact policy did to best fit and piece-wise, if
/// anything needs saying (`applies`: one of them ran).
pub fn note(u: &ContactUse, applies: bool) -> Option<String> {
    let policy = u.policy?;
    if !applies {
        return None;
    }
    let what = match policy {
        SoftPolicy::Keep => "kept",
        SoftPolicy::Drop(_) => "left out of the fabrics and the sums",
        SoftPolicy::Clamp(_) => "raised to the floor (ks in proportion)",
    };
    if u.below_floor > 0 {
        return Some(format!(
            "best fit and piece-wise: {} contacts have kn below {:.1e} of the median kn ({:.4e}): {what} (soft-contact policy {policy}); {} contacts used, the softest at {:.3e} of the median",
            u.below_floor,
            policy.floor().unwrap_or(0.0),
            u.kn_median,
            u.used,
            u.min_relative_kn
        ));
    }
    (policy == SoftPolicy::Keep && u.min_relative_kn < 1e-3).then(|| {
        format!(
            "best fit and piece-wise: contacts with kn down to {:.3e} of the median enter the flexibility sums (soft-contact policy keep) and can dominate them; --soft-contacts {} leaves them out",
            u.min_relative_kn,
            SoftPolicy::DEFAULT
        )
    })
}
