//! Phylogenies: Newick text with branch lengths parsed into a rooted tree, tips matched to
//! species names, pruning to the species analysed, and the Brownian-motion covariance matrix
//! (shared root-to-node path lengths).
//!
//! Parsing a Newick string is text parsing, not I/O: the caller reads the file.

use std::collections::{BTreeMap, BTreeSet};

use faer::Mat;

mod nexus;

/// Why a tree cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TreeError {
    /// The Newick text is malformed at byte `offset`: fix the text there.
    #[error("Newick syntax at byte {offset}: {message}")]
    Syntax {
        /// Byte offset into the text.
        offset: usize,
        /// What was wrong.
        message: String,
    },
    /// Some branches carry no length: PIC and PGLS need every branch length (a tree from a
    /// topology-only source needs lengths, such as from a dated phylogeny).
    #[error(
        "the tree has no branch lengths on {count} branch(es), such as the one above {example}"
    )]
    NoBranchLengths {
        /// Number of branches without a length.
        count: usize,
        /// One of them, described by its node.
        example: String,
    },
    /// A branch length is negative (zero-length internal branches are read as polytomies,
    /// zero-length tips are kept).
    #[error("the branch above {node} has length {length}: branch lengths must not be negative")]
    NonPositiveBranch {
        /// The node below the branch.
        node: String,
        /// Its length as read.
        length: f64,
    },
    /// A tip has no label: every tip must name a species.
    #[error("a tip without a label (after {after})")]
    UnlabelledTip {
        /// The tip or node read before it.
        after: String,
    },
    /// Two or more tips have the same label once trimmed and with `_` read as a space.
    #[error("duplicated tip label(s): {}", labels.join(", "))]
    DuplicateTips {
        /// Every duplicated label.
        labels: Vec<String>,
    },
    /// Species are not tips of the tree: add them or remove their specimens.
    #[error("species not in the tree: {}", names.join(", "))]
    MissingSpecies {
        /// Every unmatched species.
        names: Vec<String>,
    },
    /// Zero-length tips that make the covariance singular: two or more at one node (the
    /// species are identical under Brownian motion), or one at the root (variance 0).
    #[error("zero-length tip branch(es) make the covariance singular: {}; give them a length (or keep one of each set)", names.join(", "))]
    SingularTips {
        /// The tips, by label.
        names: Vec<String>,
    },
    /// A Nexus file without a `TREES` block holding a `TREE` statement.
    #[error("a Nexus file without a TREES block and TREE statement")]
    NoNexusTrees,
    /// Fewer than three tips remain: a comparative regression needs three species at least.
    #[error("the tree has {tips} tip(s) for the species analysed; at least three are needed")]
    TooFewTips {
        /// Tips found.
        tips: usize,
    },
}

/// A node of a [`Tree`].
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Index of the parent; `None` for the root.
    pub parent: Option<usize>,
    /// Indices of the children (none for a tip).
    pub children: Vec<usize>,
    /// Length of the branch above the node (ignored for the root).
    pub length: f64,
    /// The label as written (quotes removed); tips always have one.
    pub label: Option<String>,
}

/// A rooted phylogeny with positive internal branch lengths (zero-length internal branches
/// are collapsed into polytomies), tip branches of length ≥ 0 and unique tip labels. Node 0
/// is the root and every parent comes before its children.
#[derive(Debug, Clone, PartialEq)]
pub struct Tree {
    nodes: Vec<Node>,
    collapsed: usize,
}

/// The form of a name used for matching: trimmed, `_` read as a space, runs of white space
/// made one space.
///
/// ```
/// assert_eq!(comparative::tree::match_name(" Cichla_ocellaris "), "Cichla ocellaris");
/// ```
pub fn match_name(name: &str) -> String {
    name.replace('_', " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

struct Parser<'a> {
    text: &'a [u8],
    pos: usize,
}

impl Parser<'_> {
    fn err(&self, message: impl Into<String>) -> TreeError {
        TreeError::Syntax {
            offset: self.pos,
            message: message.into(),
        }
    }

    /// Skips white space and `[comments]`.
    fn skip(&mut self) -> Result<(), TreeError> {
        while let Some(&c) = self.text.get(self.pos) {
            if c.is_ascii_whitespace() {
                self.pos += 1;
            } else if c == b'[' {
                let start = self.pos;
                match self.text[start..].iter().position(|&c| c == b']') {
                    Some(end) => self.pos = start + end + 1,
                    None => return Err(self.err("unclosed `[` comment")),
                }
            } else {
                break;
            }
        }
        Ok(())
    }

    fn peek(&self) -> Option<u8> {
        self.text.get(self.pos).copied()
    }

    /// A quoted or unquoted label, or `None` when there is none here.
    fn label(&mut self) -> Result<Option<String>, TreeError> {
        self.skip()?;
        if self.peek() == Some(b'\'') {
            let start = self.pos;
            self.pos += 1;
            let mut out = Vec::new();
            loop {
                match self.peek() {
                    None => {
                        self.pos = start;
                        return Err(self.err("unclosed quoted label"));
                    }
                    Some(b'\'') if self.text.get(self.pos + 1) == Some(&b'\'') => {
                        out.push(b'\'');
                        self.pos += 2;
                    }
                    Some(b'\'') => {
                        self.pos += 1;
                        break;
                    }
                    Some(c) => {
                        out.push(c);
                        self.pos += 1;
                    }
                }
            }
            return Ok(Some(String::from_utf8_lossy(&out).into_owned()));
        }
        let start = self.pos;
        while let Some(c) = self.peek() {
            if b"(),:;[".contains(&c) {
                break;
            }
            self.pos += 1;
        }
        let raw = String::from_utf8_lossy(&self.text[start..self.pos]);
        let trimmed = raw.trim();
        Ok((!trimmed.is_empty()).then(|| trimmed.to_owned()))
    }

    /// `:length`, if present.
    fn length(&mut self) -> Result<Option<f64>, TreeError> {
        self.skip()?;
        if self.peek() != Some(b':') {
            return Ok(None);
        }
        self.pos += 1;
        self.skip()?;
        let start = self.pos;
        while let Some(c) = self.peek() {
            if c.is_ascii_digit() || b"+-.eE".contains(&c) {
                self.pos += 1;
            } else {
                break;
            }
        }
        let s = std::str::from_utf8(&self.text[start..self.pos]).unwrap_or("");
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(Some(v)),
            _ => {
                self.pos = start;
                Err(self.err(format!("`{s}` is not a branch length")))
            }
        }
    }
}

impl TreeError {
    /// The error with a syntax offset moved by `by` (a tree read from inside a longer text).
    fn shifted(self, by: usize) -> TreeError {
        match self {
            TreeError::Syntax { offset, message } => TreeError::Syntax {
                offset: offset + by,
                message,
            },
            e => e,
        }
    }
}

impl Tree {
    /// Parses one Newick tree (ending with `;`), checking that every branch has a length
    /// (not negative), every tip a label, and that no two tips share a label under
    /// [`match_name`]. A root branch length is read and ignored; polytomies are kept;
    /// zero-length internal branches are collapsed into polytomies
    /// ([`Tree::collapsed_branches`]); zero-length tips are kept (see
    /// [`Tree::singular_tips`]).
    pub fn parse(text: &str) -> Result<Self, TreeError> {
        let mut p = Parser {
            text: text.as_bytes(),
            pos: 0,
        };
        let mut nodes = vec![Node {
            parent: None,
            children: Vec::new(),
            length: f64::NAN,
            label: None,
        }];
        let mut lengths: Vec<Option<f64>> = vec![None];
        let mut cur = 0usize;
        let new_child = |nodes: &mut Vec<Node>, lengths: &mut Vec<Option<f64>>, parent: usize| {
            nodes.push(Node {
                parent: Some(parent),
                children: Vec::new(),
                length: f64::NAN,
                label: None,
            });
            lengths.push(None);
            let id = nodes.len() - 1;
            nodes[parent].children.push(id);
            id
        };
        p.skip()?;
        if p.peek().is_none() {
            return Err(p.err("empty tree"));
        }
        'nodes: loop {
            p.skip()?;
            if p.peek() == Some(b'(') {
                p.pos += 1;
                cur = new_child(&mut nodes, &mut lengths, cur);
                continue;
            }
            // A tip's (or a just-closed clade's) label and length, then any `)` that close
            // clades (each with its own label and length), then `,` or `;`.
            nodes[cur].label = p.label()?;
            lengths[cur] = p.length()?;
            loop {
                p.skip()?;
                match p.peek() {
                    Some(b')') => {
                        let Some(parent) = nodes[cur].parent else {
                            return Err(p.err("`)` without its `(`"));
                        };
                        p.pos += 1;
                        cur = parent;
                        nodes[cur].label = p.label()?;
                        lengths[cur] = p.length()?;
                    }
                    Some(b',') => {
                        let Some(parent) = nodes[cur].parent else {
                            return Err(p.err("`,` outside parentheses"));
                        };
                        p.pos += 1;
                        cur = new_child(&mut nodes, &mut lengths, parent);
                        continue 'nodes;
                    }
                    Some(b';') if cur == 0 => {
                        p.pos += 1;
                        break 'nodes;
                    }
                    Some(b';') => return Err(p.err("`;` before every `(` is closed")),
                    None => return Err(p.err("a Newick tree ends with `;`")),
                    Some(c) => return Err(p.err(format!("unexpected `{}`", c as char))),
                }
            }
        }
        p.skip()?;
        if p.peek().is_some() {
            return Err(p.err("text after the tree's `;` (one tree per file)"));
        }
        let mut tree = Tree {
            nodes,
            collapsed: 0,
        };
        tree.check(&lengths)?;
        Ok(tree.collapse_zero_internal())
    }

    /// Every tree of a file: one or more Newick trees, each ended by `;`, or a Nexus file
    /// (`#NEXUS`) whose `TREES` block holds `TREE name = newick;` statements, the tip labels
    /// translated by its `TRANSLATE` table. A syntax error's offset is into the whole text.
    pub fn parse_all(text: &str) -> Result<Vec<Tree>, TreeError> {
        let start = text.trim_start();
        if start.len() >= 6 && start[..6].eq_ignore_ascii_case("#nexus") {
            return nexus::parse(text);
        }
        let mut out = Vec::new();
        for (offset, piece) in nexus::statements(text) {
            if piece.trim().is_empty() || nexus::only_comments(piece) {
                continue;
            }
            if offset + piece.len() == text.len() {
                // Text after the last `;`: a tree without its end.
                return Err(TreeError::Syntax {
                    offset: text.len(),
                    message: "a Newick tree ends with `;`".into(),
                });
            }
            let with_end = format!("{piece};");
            out.push(Tree::parse(&with_end).map_err(|e| e.shifted(offset))?);
        }
        if out.is_empty() {
            return Err(TreeError::Syntax {
                offset: 0,
                message: "empty tree".into(),
            });
        }
        Ok(out)
    }

    /// Zero-length internal branches collapsed into polytomies while parsing.
    pub fn collapsed_branches(&self) -> usize {
        self.collapsed
    }

    /// Each internal node whose branch is 0 is removed and its children given to its parent
    /// in its place (the covariance is unchanged: the node added no shared path).
    fn collapse_zero_internal(self) -> Tree {
        let old = self.nodes;
        let zero = |i: usize| i != 0 && !old[i].children.is_empty() && old[i].length == 0.0;
        let collapsed = (0..old.len()).filter(|&i| zero(i)).count();
        if collapsed == 0 {
            return Tree {
                nodes: old,
                collapsed: 0,
            };
        }
        // The children of `i` once its zero-length internal children are dissolved.
        let expand = |i: usize| -> Vec<usize> {
            let mut out = Vec::new();
            let mut stack: Vec<usize> = old[i].children.iter().rev().copied().collect();
            while let Some(c) = stack.pop() {
                if zero(c) {
                    stack.extend(old[c].children.iter().rev().copied());
                } else {
                    out.push(c);
                }
            }
            out
        };
        let mut nodes = vec![Node {
            parent: None,
            children: Vec::new(),
            length: old[0].length,
            label: old[0].label.clone(),
        }];
        let mut stack: Vec<(usize, usize)> = expand(0).into_iter().rev().map(|c| (c, 0)).collect();
        while let Some((o, parent)) = stack.pop() {
            nodes.push(Node {
                parent: Some(parent),
                children: Vec::new(),
                length: old[o].length,
                label: old[o].label.clone(),
            });
            let id = nodes.len() - 1;
            nodes[parent].children.push(id);
            for c in expand(o).into_iter().rev() {
                stack.push((c, id));
            }
        }
        Tree { nodes, collapsed }
    }

    /// Renames tips by `map` (a Nexus `TRANSLATE` table), then checks the labels again.
    fn translated(mut self, map: &BTreeMap<String, String>) -> Result<Tree, TreeError> {
        for n in self.nodes.iter_mut().filter(|n| n.children.is_empty()) {
            if let Some(to) = n.label.as_ref().and_then(|l| map.get(l)) {
                n.label = Some(to.clone());
            }
        }
        self.check_duplicates()?;
        Ok(self)
    }

    /// The zero-length tips that make the covariance singular: two or more under one node,
    /// or any under the root.
    pub fn singular_tips(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (i, n) in self.nodes.iter().enumerate() {
            let zero: Vec<usize> = n
                .children
                .iter()
                .copied()
                .filter(|&c| self.nodes[c].children.is_empty() && self.nodes[c].length == 0.0)
                .collect();
            if zero.len() >= 2 || (i == 0 && !zero.is_empty()) {
                out.extend(zero.into_iter().map(|t| self.tip_name(t)));
            }
        }
        out
    }

    fn check(&mut self, lengths: &[Option<f64>]) -> Result<(), TreeError> {
        for i in 0..self.nodes.len() {
            if self.nodes[i].children.is_empty() && self.nodes[i].label.is_none() {
                let after = (0..i)
                    .rev()
                    .find_map(|j| self.nodes[j].label.clone())
                    .map_or_else(|| "the start".to_owned(), |l| format!("`{l}`"));
                return Err(TreeError::UnlabelledTip { after });
            }
        }
        let missing: Vec<usize> = (1..self.nodes.len())
            .filter(|&i| lengths[i].is_none())
            .collect();
        if let Some(&first) = missing.first() {
            return Err(TreeError::NoBranchLengths {
                count: missing.len(),
                example: self.describe(first),
            });
        }
        for (i, l) in lengths.iter().enumerate().skip(1) {
            let l = l.unwrap_or(f64::NAN);
            if l < 0.0 || l.is_nan() {
                return Err(TreeError::NonPositiveBranch {
                    node: self.describe(i),
                    length: l,
                });
            }
            self.nodes[i].length = l;
        }
        self.nodes[0].length = 0.0;
        self.check_duplicates()
    }

    fn check_duplicates(&self) -> Result<(), TreeError> {
        let mut seen: BTreeMap<String, usize> = BTreeMap::new();
        for t in self.tips() {
            *seen.entry(self.tip_name(t)).or_default() += 1;
        }
        let labels: Vec<String> = seen
            .into_iter()
            .filter(|(_, n)| *n > 1)
            .map(|(l, _)| l)
            .collect();
        if !labels.is_empty() {
            return Err(TreeError::DuplicateTips { labels });
        }
        Ok(())
    }

    /// A node in words: `tip \`A\``, or `the ancestor of A and B` for an internal node.
    fn describe(&self, i: usize) -> String {
        let n = &self.nodes[i];
        if n.children.is_empty() {
            return format!("tip `{}`", n.label.as_deref().unwrap_or("?"));
        }
        if let Some(l) = &n.label {
            return format!("node `{l}`");
        }
        let first = |mut j: usize| {
            while let Some(&c) = self.nodes[j].children.first() {
                j = c;
            }
            self.nodes[j].label.clone().unwrap_or_default()
        };
        let a = first(n.children[0]);
        let b = first(*n.children.last().unwrap_or(&i));
        format!("the ancestor of `{a}` and `{b}`")
    }

    /// The nodes; node 0 is the root.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// Indices of the tips, in the order written.
    pub fn tips(&self) -> Vec<usize> {
        (0..self.nodes.len())
            .filter(|&i| self.nodes[i].children.is_empty())
            .collect()
    }

    /// A tip's label under [`match_name`].
    pub fn tip_name(&self, tip: usize) -> String {
        match_name(self.nodes[tip].label.as_deref().unwrap_or(""))
    }

    /// Whether some node has more than two children (a polytomy).
    pub fn has_polytomies(&self) -> bool {
        self.nodes.iter().any(|n| n.children.len() > 2)
    }

    /// The tips of `species` (matched with [`match_name`]), in the order given; every
    /// species that is no tip is listed in the error.
    pub fn match_species<S: AsRef<str>>(&self, species: &[S]) -> Result<Vec<usize>, TreeError> {
        let by_name: BTreeMap<String, usize> = self
            .tips()
            .into_iter()
            .map(|t| (self.tip_name(t), t))
            .collect();
        let mut out = Vec::with_capacity(species.len());
        let mut missing = Vec::new();
        for s in species {
            match by_name.get(&match_name(s.as_ref())) {
                Some(&t) => out.push(t),
                None => missing.push(s.as_ref().to_owned()),
            }
        }
        if missing.is_empty() {
            Ok(out)
        } else {
            Err(TreeError::MissingSpecies { names: missing })
        }
    }

    /// Tip names (under [`match_name`]) that are not among `species`: what pruning drops.
    pub fn unused_tips<S: AsRef<str>>(&self, species: &[S]) -> Vec<String> {
        let wanted: BTreeSet<String> = species.iter().map(|s| match_name(s.as_ref())).collect();
        self.tips()
            .into_iter()
            .map(|t| self.tip_name(t))
            .filter(|n| !wanted.contains(n))
            .collect()
    }

    /// The tree reduced to `tips` (indices of this tree), in that order as its tips: other
    /// tips removed, nodes left with one child merged into it (lengths added), the root
    /// moved down to the most recent common ancestor. Fewer than three tips is an error.
    pub fn pruned(&self, tips: &[usize]) -> Result<Tree, TreeError> {
        let distinct: BTreeSet<usize> = tips.iter().copied().collect();
        if distinct.len() < 3 {
            return Err(TreeError::TooFewTips {
                tips: distinct.len(),
            });
        }
        let mut keep = vec![false; self.nodes.len()];
        for &t in &distinct {
            let mut j = Some(t);
            while let Some(k) = j {
                if keep[k] {
                    break;
                }
                keep[k] = true;
                j = self.nodes[k].parent;
            }
        }
        // The new root: the deepest kept node from which the kept tips branch.
        let kept_children = |n: usize| -> Vec<usize> {
            self.nodes[n]
                .children
                .iter()
                .copied()
                .filter(|&c| keep[c])
                .collect()
        };
        let mut root = 0;
        loop {
            let kept = kept_children(root);
            if kept.len() == 1 {
                root = kept[0];
            } else {
                break;
            }
        }
        let mut nodes = vec![Node {
            parent: None,
            children: Vec::new(),
            length: 0.0,
            label: self.nodes[root].label.clone(),
        }];
        // Depth-first copy: (old node, new parent).
        let mut stack: Vec<(usize, usize)> = self.nodes[root]
            .children
            .iter()
            .rev()
            .filter(|&&c| keep[c])
            .map(|&c| (c, 0))
            .collect();
        while let Some((mut old, parent)) = stack.pop() {
            let mut length = self.nodes[old].length;
            loop {
                let kept = kept_children(old);
                if kept.len() == 1 {
                    old = kept[0];
                    length += self.nodes[old].length;
                } else {
                    break;
                }
            }
            nodes.push(Node {
                parent: Some(parent),
                children: Vec::new(),
                length,
                label: self.nodes[old].label.clone(),
            });
            let id = nodes.len() - 1;
            nodes[parent].children.push(id);
            for &c in self.nodes[old].children.iter().rev() {
                if keep[c] {
                    stack.push((c, id));
                }
            }
        }
        let tree = Tree {
            nodes,
            collapsed: self.collapsed,
        };
        let singular = tree.singular_tips();
        if !singular.is_empty() {
            return Err(TreeError::SingularTips { names: singular });
        }
        Ok(tree)
    }

    /// Distance from the root to every node.
    pub fn depths(&self) -> Vec<f64> {
        let mut d = vec![0.0; self.nodes.len()];
        for i in 1..self.nodes.len() {
            if let Some(p) = self.nodes[i].parent {
                d[i] = d[p] + self.nodes[i].length;
            }
        }
        d
    }

    /// The Brownian-motion covariance of `tips` (indices of this tree): entry (i, j) is the
    /// length of the path shared from the root to tips i and j (the depth of their most
    /// recent common ancestor), the diagonal each tip's depth (Felsenstein 1985; Grafen 1989).
    pub fn covariance(&self, tips: &[usize]) -> Mat<f64> {
        let n = tips.len();
        let depth = self.depths();
        let mut v = Mat::<f64>::zeros(n, n);
        let mut below: Vec<Vec<usize>> = vec![Vec::new(); self.nodes.len()];
        for (row, &t) in tips.iter().enumerate() {
            below[t].push(row);
            v[(row, row)] = depth[t];
        }
        // Parents come before children, so a reverse sweep is a post-order.
        for i in (0..self.nodes.len()).rev() {
            let children = &self.nodes[i].children;
            if children.is_empty() {
                continue;
            }
            let d = depth[i];
            for a in 0..children.len() {
                for b in a + 1..children.len() {
                    for &r in &below[children[a]] {
                        for &c in &below[children[b]] {
                            v[(r, c)] = d;
                            v[(c, r)] = d;
                        }
                    }
                }
            }
            let mut all = Vec::new();
            for &c in children {
                all.append(&mut below[c]);
            }
            below[i].append(&mut all);
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_lengths_labels_and_comments() {
        let t = Tree::parse("((A:1,'B b':2)ab:0.5,[note]C_c:1.5)root:9;").unwrap();
        let names: Vec<String> = t.tips().into_iter().map(|i| t.tip_name(i)).collect();
        assert_eq!(names, ["A", "B b", "C c"]);
        let depth = t.depths();
        let tips = t.tips();
        assert_eq!(depth[tips[1]], 2.5);
        assert_eq!(t.nodes()[0].length, 0.0);
        assert!(!t.has_polytomies());
    }

    #[test]
    fn covariance_is_shared_path_length() {
        let t = Tree::parse("((A:1,B:2):0.5,C:1.5);").unwrap();
        let tips = t.match_species(&["C", "A", "B"]).unwrap();
        let v = t.covariance(&tips);
        let want = [[1.5, 0.0, 0.0], [0.0, 1.5, 0.5], [0.0, 0.5, 2.5]];
        for (i, row) in want.iter().enumerate() {
            for (j, w) in row.iter().enumerate() {
                assert_eq!(v[(i, j)], *w, "({i},{j})");
            }
        }
    }

    #[test]
    fn errors_are_named() {
        let e = |s: &str| Tree::parse(s).unwrap_err();
        assert!(matches!(
            e("((A,B),C);"),
            TreeError::NoBranchLengths { count: 4, .. }
        ));
        assert_eq!(
            e("((A:1,B:-1):1,C:1);"),
            TreeError::NonPositiveBranch {
                node: "tip `B`".into(),
                length: -1.0
            }
        );
        assert!(matches!(
            e("((A:1,B:1):-1,C:1);"),
            TreeError::NonPositiveBranch { ref node, .. } if node == "the ancestor of `A` and `B`"
        ));
        assert_eq!(
            e("((A:1,A_:1):1,C:1,' C':1);"),
            TreeError::DuplicateTips {
                labels: vec!["A".into(), "C".into()]
            }
        );
        assert!(matches!(e("((A:1,B:1):1,C:1;"), TreeError::Syntax { .. }));
        assert!(matches!(e("((A:1,B:1):1,C:1)"), TreeError::Syntax { .. }));
        assert!(matches!(
            e("(A:1,B:x);"),
            TreeError::Syntax { offset: 7, .. }
        ));
        assert!(matches!(e("(A:1,B:1);(C:1);"), TreeError::Syntax { .. }));
        assert!(matches!(e("(A:1,:1);"), TreeError::UnlabelledTip { .. }));
        let t = Tree::parse("((A:1,B:1):1,C:1);").unwrap();
        assert_eq!(
            t.match_species(&["A", "D d", "E"]).unwrap_err(),
            TreeError::MissingSpecies {
                names: vec!["D d".into(), "E".into()]
            }
        );
    }

    /// Issue 22, capability 10: trees as published.
    #[test]
    fn zero_length_branches() {
        // A zero-length internal branch is a polytomy: (A, B, C) under one node, same V.
        let t = Tree::parse("(((A:1,B:1):0,C:1):2,D:3);").unwrap();
        assert_eq!(t.collapsed_branches(), 1);
        assert!(t.has_polytomies());
        let p = Tree::parse("((A:1,B:1,C:1):2,D:3);").unwrap();
        let names = ["A", "B", "C", "D"];
        let (v, w) = (
            t.covariance(&t.match_species(&names).unwrap()),
            p.covariance(&p.match_species(&names).unwrap()),
        );
        assert_eq!(v, w);
        // One zero-length tip beside a sister is fine (V stays positive definite) ...
        let ok = Tree::parse("((A:1,B:0):1,C:2);").unwrap();
        let all = ok.match_species(&["A", "B", "C"]).unwrap();
        assert!(ok.pruned(&all).is_ok());
        assert!(ok.covariance(&all).llt(faer::Side::Lower).is_ok());
        // ... two at one node, or one at the root, are identical or invariant: named.
        let bad = Tree::parse("((A:1,B:0,C:0):1,D:0,E:1);").unwrap();
        let tips = bad.match_species(&["A", "B", "C", "D", "E"]).unwrap();
        assert_eq!(
            bad.pruned(&tips).unwrap_err(),
            TreeError::SingularTips {
                names: vec!["D".into(), "B".into(), "C".into()]
            }
        );
        // Pruned away from its zero-length sister, a zero-length tip is harmless.
        let some = bad.match_species(&["A", "B", "E"]).unwrap();
        assert!(bad.pruned(&some).is_ok());
    }

    #[test]
    fn several_trees_in_newick_and_nexus() {
        let newick = "((A:1,B:1):1,C:2);\n[second]\n((A:1,C:1):1,B:2);\n";
        let trees = Tree::parse_all(newick).unwrap();
        assert_eq!(trees.len(), 2);
        assert_eq!(trees[1].tip_name(trees[1].tips()[1]), "C");
        let nexus = "#NEXUS\n[written by hand]\nBEGIN TAXA;\n  DIMENSIONS NTAX=3;\nEND;\nBEGIN TREES;\n  TRANSLATE\n    1 Cichla_ocellaris,\n    2 'Haemulon sciurus',\n    3 Lutjanus_griseus;\n  TREE tree_1 = [&R] ((1:1,2:1):1,3:2);\n  TREE tree_2 = [&R] ((1:1,3:1):1,2:2);\nEND;\n";
        let trees = Tree::parse_all(nexus).unwrap();
        assert_eq!(trees.len(), 2);
        let names: Vec<String> = trees[0]
            .tips()
            .into_iter()
            .map(|t| trees[0].tip_name(t))
            .collect();
        assert_eq!(
            names,
            ["Cichla ocellaris", "Haemulon sciurus", "Lutjanus griseus"]
        );
        // Without a TREES block, an error; a syntax error points into the whole text.
        assert_eq!(
            Tree::parse_all("#NEXUS\nBEGIN DATA;\nEND;\n"),
            Err(TreeError::NoNexusTrees)
        );
        let text = "((A:1,B:1):1,C:2);\n((A:1,B:x):1,C:2);";
        match Tree::parse_all(text).unwrap_err() {
            TreeError::Syntax { offset, .. } => assert_eq!(&text[offset..offset + 1], "x"),
            e => panic!("{e:?}"),
        }
        assert_eq!(Tree::parse_all("((A:1,B:1):1,C:2);").unwrap().len(), 1);
        assert!(matches!(
            Tree::parse_all("((A:1,B:1):1,C:2);\n((A:1,B:1):1,C:2)\n"),
            Err(TreeError::Syntax { .. })
        ));
    }

    #[test]
    fn pruning_merges_single_children() {
        let t = Tree::parse("(((A:1,B:1):1,C:2):1,(D:1,E:1):2);").unwrap();
        let tips = t.match_species(&["A", "C", "D"]).unwrap();
        let p = t.pruned(&tips).unwrap();
        let tips2 = p.match_species(&["A", "C", "D"]).unwrap();
        let v = p.covariance(&tips2);
        let full = t.covariance(&tips);
        for i in 0..3 {
            for j in 0..3 {
                assert_eq!(v[(i, j)], full[(i, j)]);
            }
        }
        assert_eq!(p.tips().len(), 3);
        // D's branch absorbs its removed sister's parent: 2 + 1.
        assert_eq!(p.depths()[tips2[2]], 3.0);
        assert!(matches!(
            t.pruned(&tips[..2]),
            Err(TreeError::TooFewTips { tips: 2 })
        ));
        // Pruned to one clade, the root moves down to its ancestor.
        let clade = t.match_species(&["A", "B", "C"]).unwrap();
        let p = t.pruned(&clade).unwrap();
        assert_eq!(p.depths()[p.match_species(&["C"]).unwrap()[0]], 2.0);
    }
}
