//! Grashof classification of a four-bar from its link lengths.

use crate::fourbar::LinkLengths;

/// The kind of motion a four-bar allows (Grashof's criterion, s + l against p + q).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GrashofType {
    /// Grashof, shortest link is the input: the input turns fully, the output rocks.
    CrankRocker,
    /// Grashof, shortest link is the output: the output turns fully, the input rocks.
    RockerCrank,
    /// Grashof, shortest link is the ground: both input and output turn fully.
    DoubleCrank,
    /// Grashof, shortest link is the coupler: input and output both rock.
    DoubleRocker,
    /// s + l = p + q: the linkage can pass through a flattened (change-point) position.
    ChangePoint,
    /// Non-Grashof (s + l > p + q): no link turns fully (triple rocker).
    TripleRocker,
}

impl GrashofType {
    /// Snake-case label used in outputs (`"crank_rocker"`).
    pub fn label(self) -> &'static str {
        match self {
            GrashofType::CrankRocker => "crank_rocker",
            GrashofType::RockerCrank => "rocker_crank",
            GrashofType::DoubleCrank => "double_crank",
            GrashofType::DoubleRocker => "double_rocker",
            GrashofType::ChangePoint => "change_point",
            GrashofType::TripleRocker => "triple_rocker",
        }
    }

    /// Whether the linkage satisfies Grashof's condition (s + l ≤ p + q).
    pub fn is_grashof(self) -> bool {
        !matches!(self, GrashofType::TripleRocker)
    }
}

impl LinkLengths {
    /// Grashof type; lengths within `1e-9` relative of the change-point equality count as
    /// a change point.
    ///
    /// ```
    /// use linkage_core::fourbar::LinkLengths;
    /// use linkage_core::classify::GrashofType;
    /// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
    /// assert_eq!(l.grashof_type(), GrashofType::CrankRocker);
    /// ```
    pub fn grashof_type(&self) -> GrashofType {
        let all = self.as_array();
        let (mut s_idx, mut l_idx) = (0, 0);
        for i in 1..4 {
            if all[i] < all[s_idx] {
                s_idx = i;
            }
            if all[i] > all[l_idx] {
                l_idx = i;
            }
        }
        let total: f64 = all.iter().sum();
        let s_l = all[s_idx] + all[l_idx];
        let p_q = total - s_l;
        if (s_l - p_q).abs() <= 1e-9 * total {
            return GrashofType::ChangePoint;
        }
        if s_l > p_q {
            return GrashofType::TripleRocker;
        }
        match s_idx {
            0 => GrashofType::DoubleCrank,
            1 => GrashofType::CrankRocker,
            2 => GrashofType::DoubleRocker,
            _ => GrashofType::RockerCrank,
        }
    }
}
