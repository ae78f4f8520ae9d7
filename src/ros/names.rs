//! ROS 2 command-line arguments and name resolution as rcl does them: `--ros-args` with
//! `-r from:=to` (and `node:from:=to`), `-p name:=value`, `--params-file FILE` (the standard
//! `/**:` / `node_name:` / `ros__parameters:` YAML), the special remaps `__ns` and `__node`,
//! and the expansion of relative, absolute and `~/` (private) names.
//!
//! ros2-client takes names as given; the node resolves every topic here first, so a remap or
//! namespace given to this binary means what it means to a C++ or Python node.

use crate::error::{Error, Result};

/// A parameter value from the command line or a params file (the YAML scalar or list).
pub type ParamOverride = (String, serde_norway::Value);

/// What `--ros-args ... [--]` said.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// `-r [node:]from:=to`, in the order given (the first matching rule wins, as in rcl).
    pub remaps: Vec<Remap>,
    /// `-p` and `--params-file` parameter values, in the order given (later wins).
    pub params: Vec<ParamSource>,
    /// `--log-level LEVEL` if given.
    pub log_level: Option<String>,
}

/// One remapping rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    /// Only for the node of this name, if set (`node:from:=to`).
    pub node: Option<String>,
    pub from: String,
    pub to: String,
}

/// Where parameter values come from.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamSource {
    /// `-p name:=value` (the value read as YAML).
    Single(ParamOverride),
    /// `--params-file FILE`.
    File(std::path::PathBuf),
}

impl RosArgs {
    /// Parses the arguments of the `--ros-args` sections of `args`: everything after a
    /// `--ros-args` up to a `--` or the next `--ros-args`. Arguments outside such sections are
    /// not looked at. Unknown ROS arguments are errors.
    pub fn parse<S: AsRef<str>>(args: &[S]) -> Result<Self> {
        let mut out = RosArgs::default();
        let mut inside = false;
        let mut it = args.iter().map(|s| -> &str { s.as_ref() });
        while let Some(a) = it.next() {
            match (inside, a) {
                (_, "--ros-args") => inside = true,
                (true, "--") => inside = false,
                (false, _) => {}
                (true, "-r" | "--remap") => out.remaps.push(parse_remap(value(&mut it, a)?)?),
                (true, "-p" | "--param") => {
                    let (name, v) = split_assign(value(&mut it, a)?, "-p")?;
                    let v: serde_norway::Value = serde_norway::from_str(v)
                        .map_err(|e| Error::input(format!("-p {name}"), e))?;
                    out.params.push(ParamSource::Single((name.to_string(), v)));
                }
                (true, "--params-file") => {
                    out.params
                        .push(ParamSource::File(value(&mut it, a)?.into()));
                }
                (true, "--log-level") => out.log_level = Some(value(&mut it, a)?.to_string()),
                (true, other) => {
                    return Err(Error::input(
                        "--ros-args",
                        format!(
                            "unsupported argument `{other}` (supported: -r, --remap, -p, --param, \
                             --params-file, --log-level)"
                        ),
                    ));
                }
            }
        }
        Ok(out)
    }

    /// The value of the special remap `name` (`__ns`, `__node`) for node `node`, if any.
    fn special(&self, name: &str, node: &str) -> Option<&str> {
        self.remaps
            .iter()
            .find(|r| r.from == name && r.node.as_deref().is_none_or(|n| n == node))
            .map(|r| r.to.as_str())
    }
}

fn value<'a>(it: &mut impl Iterator<Item = &'a str>, flag: &str) -> Result<&'a str> {
    it.next()
        .ok_or_else(|| Error::input("--ros-args", format!("`{flag}` needs a value")))
}

fn split_assign<'a>(s: &'a str, flag: &str) -> Result<(&'a str, &'a str)> {
    s.split_once(":=")
        .filter(|(k, _)| !k.is_empty())
        .ok_or_else(|| Error::input(format!("{flag} {s}"), "expected `name:=value`"))
}

fn parse_remap(s: &str) -> Result<Remap> {
    let (lhs, to) = split_assign(s, "-r")?;
    // `node:from` -- but not the `~/` or `/` of a name.
    let (node, from) = match lhs.split_once(':') {
        Some((n, f)) if !n.is_empty() => (Some(n.to_string()), f),
        _ => (None, lhs),
    };
    if to.is_empty() {
        return Err(Error::input(format!("-r {s}"), "empty replacement"));
    }
    Ok(Remap {
        node,
        from: from.to_string(),
        to: to.to_string(),
    })
}

/// Checks one ROS name (`/a/b`, `a/b`, `~/a`): tokens of letters, digits and `_`, not
/// starting with a digit, no empty token, no `__`.
pub fn validate_name(name: &str) -> Result<()> {
    let bad = |why: &str| Err(Error::input(format!("ROS name `{name}`"), why));
    let body = name
        .strip_prefix("~/")
        .or_else(|| name.strip_prefix('/'))
        .unwrap_or(name);
    if name.is_empty() || name == "~" {
        return if name == "~" { Ok(()) } else { bad("is empty") };
    }
    if body.is_empty() {
        return if name == "/" {
            Ok(())
        } else {
            bad("is empty after its prefix")
        };
    }
    for token in body.split('/') {
        if token.is_empty() {
            return bad("has an empty token (`//` or a trailing `/`)");
        }
        if token.starts_with(|c: char| c.is_ascii_digit()) {
            return bad("has a token starting with a digit");
        }
        if !token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return bad("may only contain letters, digits, `_` and `/`");
        }
        if token.contains("__") {
            return bad("may not contain `__`");
        }
    }
    Ok(())
}

/// A node's identity and the rules that turn the names it uses into absolute topic names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NameResolver {
    /// The node's base name (after `__node`).
    pub node: String,
    /// Absolute namespace (after `__ns`), `/` for the root.
    pub namespace: String,
    remaps: Vec<(String, String)>,
}

impl NameResolver {
    /// The node `default_node` in `default_ns`, changed by `__node` / `__ns` of `args`; the
    /// remap rules of `args` that apply to this node (by its final name).
    pub fn new(default_node: &str, default_ns: &str, args: &RosArgs) -> Result<Self> {
        let node = args
            .special("__node", default_node)
            .or_else(|| args.special("__name", default_node))
            .unwrap_or(default_node)
            .to_string();
        validate_name(&node)?;
        if node.contains('/') || node.starts_with('~') {
            return Err(Error::input(
                format!("node name `{node}`"),
                "must be a single token",
            ));
        }
        let ns = args.special("__ns", &node).unwrap_or(default_ns);
        let namespace = if ns.starts_with('/') {
            ns.to_string()
        } else {
            format!("/{ns}")
        };
        let namespace = match namespace.trim_end_matches('/') {
            "" => "/".to_string(),
            n => n.to_string(),
        };
        validate_name(&namespace)?;
        let mut r = NameResolver {
            node,
            namespace,
            remaps: Vec::new(),
        };
        for rule in &args.remaps {
            if rule.from.starts_with("__") || rule.node.as_deref().is_some_and(|n| n != r.node) {
                continue;
            }
            let pair = (r.expand(&rule.from)?, r.expand(&rule.to)?);
            r.remaps.push(pair);
        }
        Ok(r)
    }

    /// `/ns/node`.
    pub fn fully_qualified_node(&self) -> String {
        join(&self.namespace, &self.node)
    }

    /// Expands `name` to an absolute name without remapping: `~` and `~/x` are under the
    /// node's own name, `/x` stays, `x` goes under the namespace; `{node}` and `{ns}` are
    /// substituted first.
    pub fn expand(&self, name: &str) -> Result<String> {
        let name = name
            .replace("{node}", &self.node)
            .replace("{ns}", self.namespace.trim_start_matches('/'));
        validate_name(&name)?;
        Ok(if name == "~" {
            self.fully_qualified_node()
        } else if let Some(rest) = name.strip_prefix("~/") {
            join(&self.fully_qualified_node(), rest)
        } else if name.starts_with('/') {
            name
        } else {
            join(&self.namespace, &name)
        })
    }

    /// The absolute name of topic `name` after remapping (the first rule whose expanded
    /// `from` equals the expanded name applies).
    pub fn resolve(&self, name: &str) -> Result<String> {
        let expanded = self.expand(name)?;
        Ok(self
            .remaps
            .iter()
            .find(|(from, _)| *from == expanded)
            .map(|(_, to)| to.clone())
            .unwrap_or(expanded))
    }
}

fn join(base: &str, rest: &str) -> String {
    if base == "/" {
        format!("/{rest}")
    } else {
        format!("{base}/{rest}")
    }
}

/// Whether the params-file node key `pattern` (`/**`, `node`, `/ns/node`, `/*/node`, ...)
/// matches the fully qualified node name `fqn`: `*` matches one token, `**` any number.
pub fn node_key_matches(pattern: &str, fqn: &str) -> bool {
    let pattern = if pattern.starts_with('/') {
        pattern.to_string()
    } else {
        format!("/{pattern}")
    };
    let p: Vec<&str> = pattern.split('/').filter(|t| !t.is_empty()).collect();
    let n: Vec<&str> = fqn.split('/').filter(|t| !t.is_empty()).collect();
    glob(&p, &n)
}

fn glob(p: &[&str], n: &[&str]) -> bool {
    match p.split_first() {
        None => n.is_empty(),
        Some((&"**", rest)) => (0..=n.len()).any(|k| glob(rest, &n[k..])),
        Some((tok, rest)) => n
            .split_first()
            .is_some_and(|(first, nrest)| (*tok == "*" || tok == first) && glob(rest, nrest)),
    }
}

/// The parameters a params file gives node `fqn`: the `ros__parameters` of every node key
/// that matches, in file order, nested maps flattened with `.` (`filter: {particles: 5}` is
/// `filter.particles`).
pub fn params_from_file(text: &str, what: &str, fqn: &str) -> Result<Vec<ParamOverride>> {
    let doc: serde_norway::Mapping =
        serde_norway::from_str(text).map_err(|e| Error::input(format!("params file {what}"), e))?;
    let mut out = Vec::new();
    for (key, node) in &doc {
        let Some(k) = key.as_str() else {
            return Err(Error::input(
                format!("params file {what}"),
                "node keys must be strings",
            ));
        };
        if !node_key_matches(k, fqn) {
            continue;
        }
        let Some(params) = node.get("ros__parameters") else {
            return Err(Error::input(
                format!("params file {what}, node `{k}`"),
                "has no `ros__parameters` map",
            ));
        };
        flatten("", params, &mut out, what)?;
    }
    Ok(out)
}

fn flatten(
    prefix: &str,
    v: &serde_norway::Value,
    out: &mut Vec<ParamOverride>,
    what: &str,
) -> Result<()> {
    match v {
        serde_norway::Value::Mapping(m) => {
            for (k, v) in m {
                let Some(k) = k.as_str() else {
                    return Err(Error::input(
                        format!("params file {what}"),
                        format!("parameter key under `{prefix}` is not a string"),
                    ));
                };
                let name = if prefix.is_empty() {
                    k.to_string()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, v, out, what)?;
            }
        }
        other => out.push((prefix.to_string(), other.clone())),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> RosArgs {
        RosArgs::parse(&s.split_whitespace().collect::<Vec<_>>()).unwrap()
    }

    #[test]
    fn relative_private_and_absolute_names_expand() {
        let r = NameResolver::new("grouper", "/", &args("")).unwrap();
        assert_eq!(r.resolve("image").unwrap(), "/image");
        assert_eq!(r.resolve("~/markers").unwrap(), "/grouper/markers");
        let r = NameResolver::new("grouper", "/", &args("--ros-args -r __ns:=/robot/cam")).unwrap();
        assert_eq!(r.fully_qualified_node(), "/robot/cam/grouper");
        assert_eq!(r.resolve("image").unwrap(), "/robot/cam/image");
        assert_eq!(
            r.resolve("~/contours").unwrap(),
            "/robot/cam/grouper/contours"
        );
        assert_eq!(r.resolve("/abs").unwrap(), "/abs");
        assert_eq!(r.resolve("{node}_out").unwrap(), "/robot/cam/grouper_out");
    }

    #[test]
    fn remaps_apply_after_expansion_and_per_node() {
        let a = args(
            "x --ros-args -r image:=/camera/image_raw -r other:~/markers:=viz -r __node:=g2 \
             -r g2:~/path:=/best -- --ros-args -r ns_only:=/z",
        );
        let r = NameResolver::new("grouper", "/ns", &a).unwrap();
        assert_eq!(r.node, "g2");
        assert_eq!(r.resolve("image").unwrap(), "/camera/image_raw");
        assert_eq!(r.resolve("~/markers").unwrap(), "/ns/g2/markers"); // rule for `other`
        assert_eq!(r.resolve("~/path").unwrap(), "/best");
        assert_eq!(r.resolve("ns_only").unwrap(), "/z");
    }

    #[test]
    fn bad_arguments_and_names_are_refused() {
        assert!(RosArgs::parse(&["--ros-args", "-r"]).is_err());
        assert!(RosArgs::parse(&["--ros-args", "-r", "nofrom"]).is_err());
        assert!(RosArgs::parse(&["--ros-args", "--enclave", "x"]).is_err());
        assert!(RosArgs::parse(&["--enclave", "x"]).is_ok()); // outside --ros-args: not ours
        for bad in ["a//b", "1a", "a-b", "a/", "a__b", ""] {
            assert!(validate_name(bad).is_err(), "{bad}");
        }
        assert!(NameResolver::new("n", "/", &args("--ros-args -r __node:=a/b")).is_err());
    }

    #[test]
    fn params_come_from_matching_node_keys_in_order() {
        let yaml = "/**:\n  ros__parameters:\n    a: 1\n    filter:\n      particles: 7\n\
                    grouper:\n  ros__parameters:\n    a: 2\n\
                    /other/grouper:\n  ros__parameters:\n    a: 3\n\
                    /*/grouper:\n  ros__parameters:\n    b: [1.5, 2.5]\n";
        let p = params_from_file(yaml, "t.yaml", "/grouper").unwrap();
        let names: Vec<&str> = p.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["a", "filter.particles", "a"]);
        assert_eq!(p[2].1, serde_norway::Value::from(2));
        let q = params_from_file(yaml, "t.yaml", "/x/grouper").unwrap();
        assert_eq!(q.last().unwrap().0, "b");
        assert!(node_key_matches("/**/grouper", "/a/b/grouper"));
        assert!(!node_key_matches("/*/grouper", "/a/b/grouper"));
        assert!(params_from_file("n:\n  x: 1\n", "t", "/n").is_err());
        let a = args("--ros-args -p rate:=2.5 --params-file f.yaml -p s:=hi");
        assert_eq!(a.params.len(), 3);
        assert_eq!(
            a.params[0],
            ParamSource::Single(("rate".into(), serde_norway::Value::from(2.5)))
        );
    }
}
