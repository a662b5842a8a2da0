//! The link tree of a URDF: which joint holds each link, which links hang below it, and the
//! chain between two links.

use std::collections::HashMap;

use urdf_rs::JointType;

use super::error::ModelError;
use super::names::close_names;

/// The name a tip link gets preferred by when leaves tie: the ROS-Industrial flange frame.
pub const FLANGE_NAME: &str = "tool0";

/// Index over a parsed URDF's links and joints.
pub(crate) struct Tree<'a> {
    urdf: &'a urdf_rs::Robot,
    links: HashMap<&'a str, usize>,
    joints: HashMap<&'a str, usize>,
    /// Per link: the joint whose child it is.
    parent: Vec<Option<usize>>,
    /// Per link: the joints whose parent it is, in document order.
    children: Vec<Vec<usize>>,
}

impl<'a> Tree<'a> {
    /// Indexes `urdf`, checking that names are unique, that every joint names defined links
    /// and that no link has two parents.
    pub fn new(urdf: &'a urdf_rs::Robot) -> Result<Self, ModelError> {
        let mut links = HashMap::new();
        for (i, link) in urdf.links.iter().enumerate() {
            if links.insert(link.name.as_str(), i).is_some() {
                return Err(ModelError::Duplicate {
                    what: "link",
                    name: link.name.clone(),
                });
            }
        }
        let mut joints = HashMap::new();
        let mut parent = vec![None; urdf.links.len()];
        let mut children = vec![Vec::new(); urdf.links.len()];
        for (j, joint) in urdf.joints.iter().enumerate() {
            if joints.insert(joint.name.as_str(), j).is_some() {
                return Err(ModelError::Duplicate {
                    what: "joint",
                    name: joint.name.clone(),
                });
            }
            let find = |role: &'static str, link: &str| {
                links
                    .get(link)
                    .copied()
                    .ok_or_else(|| ModelError::MissingLink {
                        joint: joint.name.clone(),
                        role,
                        link: link.to_string(),
                    })
            };
            let p = find("parent", &joint.parent.link)?;
            let c = find("child", &joint.child.link)?;
            if let Some(other) = parent[c].replace(j) {
                return Err(ModelError::NotATree {
                    link: joint.child.link.clone(),
                    problem: format!(
                        "it is the child of two joints, {:?} and {:?}",
                        urdf.joints[other].name, joint.name
                    ),
                });
            }
            children[p].push(j);
        }
        Ok(Self {
            urdf,
            links,
            joints,
            parent,
            children,
        })
    }

    /// The parsed URDF.
    pub fn urdf(&self) -> &'a urdf_rs::Robot {
        self.urdf
    }

    /// The name of link `index`.
    pub fn link_name(&self, index: usize) -> &'a str {
        &self.urdf.links[index].name
    }

    /// The index of the joint named `name`.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joints.get(name).copied()
    }

    /// The link named `name`; `role` (`base` or `tip`) is for the error.
    pub fn link(&self, name: &str, role: &'static str) -> Result<usize, ModelError> {
        self.links
            .get(name)
            .copied()
            .ok_or_else(|| ModelError::UnknownLink {
                role,
                name: name.to_string(),
                close: close_names(name, self.urdf.links.iter().map(|l| l.name.as_str()), 4),
            })
    }

    /// The single link that is no joint's child.
    pub fn root(&self) -> Result<usize, ModelError> {
        let roots: Vec<usize> = (0..self.parent.len())
            .filter(|&l| self.parent[l].is_none())
            .collect();
        match roots.as_slice() {
            [root] => Ok(*root),
            _ => Err(ModelError::Roots {
                roots: roots
                    .iter()
                    .map(|&l| self.link_name(l).to_string())
                    .collect(),
            }),
        }
    }

    /// The joints from `base` down to `tip`, in chain order.
    pub fn path(&self, base: usize, tip: usize) -> Result<Vec<usize>, ModelError> {
        let mut joints = Vec::new();
        let mut link = tip;
        while link != base {
            let Some(j) = self.parent[link] else {
                let mut path_to_tip: Vec<String> = joints
                    .iter()
                    .map(|&j: &usize| self.urdf.joints[j].child.link.clone())
                    .collect();
                path_to_tip.push(self.link_name(link).to_string());
                path_to_tip.reverse();
                return Err(ModelError::NoPath {
                    base: self.link_name(base).to_string(),
                    tip: self.link_name(tip).to_string(),
                    path_to_tip,
                });
            };
            if joints.len() > self.urdf.joints.len() {
                return Err(ModelError::NotATree {
                    link: self.link_name(tip).to_string(),
                    problem: "its ancestors form a loop".to_string(),
                });
            }
            joints.push(j);
            link = self.links[self.urdf.joints[j].parent.link.as_str()];
        }
        joints.reverse();
        Ok(joints)
    }

    /// The default tip below `base`: the leaf at the end of the longest chain (most joints).
    ///
    /// Ties are broken, in this order, by the fewest movable joints (a flange or TCP frame
    /// fixed to the last moving link wins over a gripper finger behind one more joint), then
    /// by the name [`FLANGE_NAME`], then by the first leaf in depth-first document order.
    pub fn default_tip(&self, base: usize) -> usize {
        // (link, joints from base, movable joints from base)
        let mut stack = vec![(base, 0usize, 0usize)];
        let mut visited = vec![false; self.parent.len()];
        let mut best: Option<((usize, isize, bool), usize)> = None;
        while let Some((link, depth, movable)) = stack.pop() {
            if std::mem::replace(&mut visited[link], true) {
                continue;
            }
            let children = &self.children[link];
            if children.is_empty() {
                let score = (
                    depth,
                    -(movable as isize),
                    self.link_name(link) == FLANGE_NAME,
                );
                // Strictly greater: the first leaf in document order keeps a full tie.
                if best.is_none_or(|(b, _)| score > b) {
                    best = Some((score, link));
                }
            }
            for &j in children.iter().rev() {
                let joint = &self.urdf.joints[j];
                let moves = usize::from(joint.joint_type != JointType::Fixed);
                let child = self.links[joint.child.link.as_str()];
                stack.push((child, depth + 1, movable + moves));
            }
        }
        best.map_or(base, |(_, link)| link)
    }
}
