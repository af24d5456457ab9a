//! What brings text in from outside the element: includes (with namespaces and glob
//! patterns), properties, the `$(...)` substitutions and `xacro.load_yaml`.

use super::*;

impl<'a> Processor<'a> {
    pub(super) fn include(
        &mut self,
        e: &Element,
        macros: &Rc<Macros>,
        symbols: &Rc<Table>,
        out: &mut Vec<Node>,
        attrs: &mut Vec<(String, String)>,
    ) -> Result<()> {
        let spec = self.text(self.required(e, "filename")?, symbols, e)?;
        let optional = match e.attr("optional") {
            Some(o) => {
                let v = self.eval_text(o, symbols, e)?;
                self.boolean(&v, o, e)?
            }
            None => false,
        };
        let (ns_macros, ns_symbols) = match e.attr("ns") {
            Some(ns) => {
                let ns = self.text(ns, symbols, e)?;
                let m = Rc::new(Macros::default());
                let s = Table::new(Some(symbols.clone()), true);
                macros
                    .entries
                    .borrow_mut()
                    .insert(ns.clone(), MacroEntry::Namespace(m.clone(), s.clone()));
                symbols.set(&ns, Value::Namespace(s.clone()), false);
                (m, s)
            }
            None => (macros.clone(), symbols.clone()),
        };
        let spec = self.absolute(&spec);
        let files = if spec.contains(['*', '?', '[']) {
            let mut found: Vec<PathBuf> = glob::glob(&spec)
                .map_err(|err| self.failure(e, format!("bad include pattern \"{spec}\": {err}")))?
                .filter_map(std::result::Result::ok)
                .collect();
            found.sort();
            if found.is_empty() {
                self.warnings.push(format!(
                    "include tag's filename spec \"{spec}\" matched no files"
                ));
            }
            found
        } else {
            vec![PathBuf::from(&spec)]
        };
        if self.files.len() > MAX_INCLUDE_DEPTH {
            return Err(self.failure(e, format!("includes nest deeper than {MAX_INCLUDE_DEPTH} files: does a file include itself?")));
        }
        for file in files {
            if optional && !file.exists() {
                continue;
            }
            if !file.is_file() {
                return Err(self.failure(e, format!("included file {} not found", file.display())));
            }
            let root = self.parse(&file, Some(e))?;
            self.files.push(root.file.clone());
            let result = self.eval_nodes(&root.children, &ns_macros, &ns_symbols);
            self.files.pop();
            let (children, added) = result?;
            out.extend(children);
            attrs.extend(added);
        }
        Ok(())
    }

    /// python xacro's `abs_filename_spec`: a relative name is relative to the file being read.
    pub(super) fn absolute(&self, spec: &str) -> String {
        let path = Path::new(spec);
        if path.is_absolute() {
            return spec.to_string();
        }
        match self.files.last().and_then(|f| f.parent()) {
            Some(dir) => dir.join(path).to_string_lossy().into_owned(),
            None => spec.to_string(),
        }
    }

    pub(super) fn property(&mut self, e: &Rc<Element>, symbols: &Rc<Table>) -> Result<()> {
        let name = self.text(self.required(e, "name")?, symbols, e)?;
        if !is_identifier(&name) {
            return Err(self.failure(
                e,
                format!("property names must be valid python identifiers: {name}"),
            ));
        }
        if name.starts_with("__") {
            return Err(self.failure(
                e,
                format!("property names must not start with a double underscore: {name}"),
            ));
        }
        let remove = match e.attr("remove") {
            Some(r) => {
                let v = self.eval_text(r, symbols, e)?;
                self.boolean(&v, r, e)?
            }
            None => false,
        };
        let (value, default) = (e.attr("value"), e.attr("default"));
        if usize::from(value.is_some()) + usize::from(default.is_some()) + usize::from(remove) > 1 {
            return Err(self.failure(
                e,
                format!(
                    "property attributes default, value and remove are mutually exclusive: {name}"
                ),
            ));
        }
        if remove {
            symbols.remove(&name);
            return Ok(());
        }
        let mut value = value.map(str::to_string);
        if let Some(default) = default {
            if symbols.contains(&name) {
                return Ok(());
            }
            value = Some(default.to_string());
        }
        let lazy_text = e.attr("lazy_eval").unwrap_or("true").to_string();
        let lazy_value = self.eval_text(&lazy_text, symbols, e)?;
        let mut lazy = self.boolean(&lazy_value, &lazy_text, e)?;
        let target = match e.attr("scope") {
            Some("global") => {
                lazy = false;
                symbols.top()
            }
            Some("parent") => match &symbols.parent {
                Some(parent) => {
                    lazy = false;
                    let mut target = parent.clone();
                    if !symbols.namespace {
                        while target.namespace {
                            match target.parent.clone() {
                                Some(p) => target = p,
                                None => break,
                            }
                        }
                    }
                    target
                }
                None => {
                    self.warnings
                        .push(format!("{name}: no parent scope at global scope"));
                    return Ok(());
                }
            },
            Some(other) if other != "local" => {
                return Err(self.failure(
                    e,
                    format!("unknown property scope \"{other}\" (local, parent or global)"),
                ));
            }
            _ => symbols.clone(),
        };
        match value {
            Some(text) => {
                let value = if lazy {
                    Value::str(&text)
                } else {
                    self.eval_text(&text, symbols, e)?
                };
                target.set(&name, value, lazy);
            }
            None => target.set(&format!("**{name}"), Value::Block(e.clone()), false),
        }
        Ok(())
    }

    pub(super) fn extension(&mut self, text: &str) -> std::result::Result<String, String> {
        let words: Vec<&str> = text.split_whitespace().collect();
        match words.as_slice() {
            ["find", package] => self
                .packages
                .get(package)
                .map(|p| std::path::absolute(&p).unwrap_or(p).to_string_lossy().into_owned())
                .ok_or_else(|| format!("$(find {package}): {}", self.packages.describe_search(package))),
            ["arg", name] => self
                .args
                .get(*name)
                .cloned()
                .ok_or_else(|| format!("undefined substitution argument `{name}`: declare it with <xacro:arg name=\"{name}\" default=\"...\"/> or pass --xacro-arg {name}=VALUE")),
            ["env", name] => std::env::var(name).map_err(|_| format!("$(env {name}): the environment variable is not set")),
            ["optenv", name, default @ ..] => Ok(std::env::var(name).unwrap_or_else(|_| default.join(" "))),
            ["dirname"] => {
                let file = self.files.last().ok_or("$(dirname) outside a file")?;
                let dir = file.parent().unwrap_or(Path::new("."));
                Ok(std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf()).to_string_lossy().into_owned())
            }
            ["cwd"] => std::env::current_dir()
                .map(|d| d.to_string_lossy().into_owned())
                .map_err(|e| format!("$(cwd): {e}")),
            ["eval", ..] => {
                let source = text.trim_start()["eval".len()..].trim();
                let mut host = ArgHost { args: &self.args };
                expr::eval(source, &mut host).map(|v| v.to_text()).map_err(|m| format!("$(eval {source}): {m}"))
            }
            [command, ..] => Err(format!("the substitution $({command} ...) is not supported")),
            [] => Err("empty substitution $()".into()),
        }
    }

    pub(super) fn load_yaml(&mut self, filename: &str) -> std::result::Result<Value, String> {
        let path = PathBuf::from(self.absolute(filename));
        let text = crate::read_text(&path).map_err(|e| format!("xacro.load_yaml: {e}"))?;
        let documents = crate::yaml::parse(&text)
            .map_err(|e| format!("xacro.load_yaml: {}: {e}", path.display()))?;
        match documents.into_iter().next() {
            Some(document) => yaml_value(document, &path),
            None => Ok(Value::None),
        }
    }
}

pub(super) fn yaml_value(yaml: saphyr::Yaml, path: &Path) -> std::result::Result<Value, String> {
    use saphyr::{Scalar, Yaml};
    Ok(match yaml {
        Yaml::Value(Scalar::Null) => Value::None,
        Yaml::Value(Scalar::Boolean(b)) => Value::Bool(b),
        Yaml::Value(Scalar::Integer(i)) => Value::Int(i),
        Yaml::Value(Scalar::FloatingPoint(f)) => Value::Float(*f),
        Yaml::Value(Scalar::String(s)) => Value::str(&s),
        Yaml::Sequence(items) => Value::list(
            items
                .into_iter()
                .map(|y| yaml_value(y, path))
                .collect::<std::result::Result<_, _>>()?,
        ),
        Yaml::Mapping(map) => {
            let mut items = Vec::new();
            for (k, v) in map {
                dict_insert(&mut items, yaml_value(k, path)?, yaml_value(v, path)?);
            }
            Value::dict(items)
        }
        Yaml::Tagged(tag, inner) => {
            let factor = match tag.suffix.as_ref() {
                "radians" | "meters" => 1.0,
                "degrees" => std::f64::consts::PI / 180.0,
                "millimeters" => 0.001,
                "foot" => 0.3048,
                "inches" => 0.0254,
                other => {
                    return Err(format!(
                        "{}: the YAML tag !{other} is not supported",
                        path.display()
                    ))
                }
            };
            let text = match *inner {
                Yaml::Value(Scalar::Integer(i)) => i.to_string(),
                Yaml::Value(Scalar::FloatingPoint(f)) => crate::value::float_repr(*f),
                Yaml::Value(Scalar::String(s)) => s.to_string(),
                Yaml::Representation(s, ..) => s.to_string(),
                _ => {
                    return Err(format!(
                        "{}: the tag !{} applies to a number",
                        path.display(),
                        tag.suffix
                    ))
                }
            };
            let mut host = ArgHost {
                args: &HashMap::new(),
            };
            let value = expr::eval(&text, &mut host)
                .map_err(|m| format!("{}: !{} {text}: {m}", path.display(), tag.suffix))?;
            match value.number() {
                Some(n) => Value::Float(n.as_f64() * factor),
                None => {
                    return Err(format!(
                        "{}: !{} {text} is not a number",
                        path.display(),
                        tag.suffix
                    ))
                }
            }
        }
        Yaml::Representation(text, ..) => yaml_value(Yaml::value_from_str(&text), path)?,
        Yaml::Alias(_) => {
            return Err(format!(
                "{}: YAML aliases are not supported",
                path.display()
            ))
        }
        Yaml::BadValue => {
            return Err(format!(
                "{}: the YAML holds an invalid value",
                path.display()
            ))
        }
    })
}
