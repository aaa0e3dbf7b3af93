//! Skeletons: joints in a hierarchy (parents before children, roots −1) with rest local
//! transforms (translation, rotation, scale; glTF's T·R·S).

use crate::batch::{check_finite_n, check_unit};
use crate::error::{CoreError, Result};
use crate::quat::Quat;

/// A validated joint hierarchy with rest local transforms.
#[derive(Clone, Debug)]
pub struct Skeleton {
    names: Vec<String>,
    parents: Vec<Option<usize>>,
    translations: Vec<[f64; 3]>,
    rotations: Vec<Quat>,
    scales: Vec<[f64; 3]>,
}

fn joint(names: &[String], j: usize) -> String {
    match names.get(j) {
        Some(n) => format!("joint {j} ({n:?})"),
        None => format!("joint {j}"),
    }
}

fn check_names(names: &[String]) -> Result<()> {
    let mut seen = std::collections::HashMap::with_capacity(names.len());
    for (j, n) in names.iter().enumerate() {
        if let Some(first) = seen.insert(n.as_str(), j) {
            return Err(CoreError::InvalidArgument {
                arg: "names",
                what: format!(
                    "must be unique: joint {j} is named {n:?}, as joint {first} is already"
                ),
            });
        }
    }
    Ok(())
}

fn check_parent_range(names: &[String], parents: &[i64]) -> Result<()> {
    let n = parents.len();
    for (j, &p) in parents.iter().enumerate() {
        if p < -1 || p >= n as i64 {
            return Err(CoreError::InvalidArgument {
                arg: "parents",
                what: format!(
                    "of {} is {p}: a parent index must be -1 (a root) or a joint index in \
                     [0, {n})",
                    joint(names, j)
                ),
            });
        }
        if p == j as i64 {
            return Err(CoreError::InvalidArgument {
                arg: "parents",
                what: format!("of {} is the joint itself (a cycle)", joint(names, j)),
            });
        }
    }
    Ok(())
}

/// Order joints so that every parent comes before its children: the permutation `perm`
/// (new joint `i` is given joint `perm[i]`). Joints keep their given order where the
/// hierarchy allows it (a stable topological sort: each joint comes as early as its parent
/// allows, ties by given index). Errors on a parent index out of range and on a cycle, naming a
/// joint on it.
pub fn order_joints(names: &[String], parents: &[i64]) -> Result<Vec<usize>> {
    if names.len() != parents.len() {
        return Err(CoreError::Length {
            arg: "parents",
            expected: format!("{} (one per joint name)", names.len()),
            got: parents.len(),
        });
    }
    check_parent_range(names, parents)?;
    let n = parents.len();
    let mut children: Vec<Vec<usize>> = vec![vec![]; n];
    let mut roots = vec![];
    for (j, &p) in parents.iter().enumerate() {
        if p < 0 {
            roots.push(j);
        } else {
            children[p as usize].push(j);
        }
    }
    // Kahn's algorithm with a min-heap on the given index: stable and deterministic.
    let mut heap: std::collections::BinaryHeap<std::cmp::Reverse<usize>> =
        roots.into_iter().map(std::cmp::Reverse).collect();
    let mut perm = Vec::with_capacity(n);
    while let Some(std::cmp::Reverse(j)) = heap.pop() {
        perm.push(j);
        for &c in &children[j] {
            heap.push(std::cmp::Reverse(c));
        }
    }
    if perm.len() < n {
        let mut placed = vec![false; n];
        for &j in &perm {
            placed[j] = true;
        }
        let j = (0..n).find(|&j| !placed[j]).unwrap_or(0);
        // walk up from j until a joint repeats: that joint is on the cycle
        let mut seen = vec![false; n];
        let mut k = j;
        while !seen[k] {
            seen[k] = true;
            k = parents[k] as usize;
        }
        return Err(CoreError::InvalidArgument {
            arg: "parents",
            what: format!(
                "form a cycle through {} (following parents from it leads back to it)",
                joint(names, k)
            ),
        });
    }
    Ok(perm)
}

impl Skeleton {
    /// Build a skeleton. `parents[j]` is `-1` for a root or the index of `j`'s parent, which
    /// must be smaller than `j` (parents before children; see [`order_joints`] for input in any
    /// order). `translations`, `rotations` (unit, x y z w) and `scales` are the rest local
    /// transforms, one per joint; `None` gives zeros, identities and ones.
    ///
    /// Errors (each naming the joint): a name used twice, a parent out of range, a parent
    /// after its child (or a cycle), lengths that disagree, a non-finite or non-unit value.
    pub fn new(
        names: Vec<String>,
        parents: &[i64],
        translations: Option<&[[f64; 3]]>,
        rotations: Option<&[Quat]>,
        scales: Option<&[[f64; 3]]>,
    ) -> Result<Skeleton> {
        let n = names.len();
        if parents.len() != n {
            return Err(CoreError::Length {
                arg: "parents",
                expected: format!("{n} (one per joint name)"),
                got: parents.len(),
            });
        }
        check_names(&names)?;
        check_parent_range(&names, parents)?;
        for (j, &p) in parents.iter().enumerate() {
            if p > j as i64 {
                // is it a cycle, or only out of order?
                let what = match order_joints(&names, parents) {
                    Err(e) => return Err(e),
                    Ok(_) => format!(
                        "of {} is {p}, after the joint itself: parents must come before their \
                         children (order the joints first, e.g. with Skeleton.ordered)",
                        joint(&names, j)
                    ),
                };
                return Err(CoreError::InvalidArgument {
                    arg: "parents",
                    what,
                });
            }
        }
        let len = |arg: &'static str, got: usize| -> Result<()> {
            if got == n {
                Ok(())
            } else {
                Err(CoreError::Length {
                    arg,
                    expected: format!("{n} (one per joint)"),
                    got,
                })
            }
        };
        let translations = match translations {
            Some(t) => {
                len("translations", t.len())?;
                check_finite_n("translations", t)?;
                t.to_vec()
            }
            None => vec![[0.0; 3]; n],
        };
        let rotations = match rotations {
            Some(r) => {
                len("rotations", r.len())?;
                check_unit::<f64>("rotations", r)?;
                r.to_vec()
            }
            None => vec![[0.0, 0.0, 0.0, 1.0]; n],
        };
        let scales = match scales {
            Some(s) => {
                len("scales", s.len())?;
                check_finite_n("scales", s)?;
                s.to_vec()
            }
            None => vec![[1.0; 3]; n],
        };
        Ok(Skeleton {
            names,
            parents: parents
                .iter()
                .map(|&p| if p < 0 { None } else { Some(p as usize) })
                .collect(),
            translations,
            rotations,
            scales,
        })
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.names.len()
    }
    /// No joints at all.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
    /// Joint names.
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// Parent of each joint (`None` for roots); always before the joint.
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }
    /// Rest local translations.
    pub fn translations(&self) -> &[[f64; 3]] {
        &self.translations
    }
    /// Rest local rotations.
    pub fn rotations(&self) -> &[Quat] {
        &self.rotations
    }
    /// Rest local scales.
    pub fn scales(&self) -> &[[f64; 3]] {
        &self.scales
    }
    /// Index of the joint named `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
    /// `joint 3 ("LeftArm")`, for messages.
    pub fn describe(&self, j: usize) -> String {
        joint(&self.names, j)
    }
}
