//! `cspace.CSpace`: a computed or loaded C-space, its arrays handed to NumPy without a copy.

use crate::calls::{off_the_gil, to_python};
use crate::errors::{raise, value_error};
use crate::scene::Scene;
use cspace::collision::Variant;
use cspace::cspace::CSpace as Stored;
use cspace::Error;
use numpy::{PyArray, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// A computed or loaded C-space: the occupancy grid over the task's axes (1 = some checked
/// pair within delta), each pair's factor over its own axes, and how it was made.
#[pyclass(frozen, module = "cspace")]
pub(crate) struct CSpace {
    pub(crate) inner: Stored,
}

impl CSpace {
    /// A read-only NumPy view of `cells` (shaped `shape`) that keeps `owner` alive: no copy.
    fn view<'py>(
        owner: &Bound<'py, CSpace>,
        cells: &[u8],
        shape: Vec<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let view = ndarray::ArrayViewD::from_shape(ndarray::IxDyn(&shape), cells)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        // Safety: the cells belong to `owner`, a frozen object that never changes them and
        // that the array keeps alive as its base; the array is made read-only below.
        let array = unsafe { PyArray::borrow_from_array(&view, owner.clone().into_any()) };
        let kwargs = PyDict::new(owner.py());
        kwargs.set_item("write", false)?;
        array.call_method("setflags", (), Some(&kwargs))?;
        Ok(array.into_any())
    }
}

#[pymethods]
impl CSpace {
    /// The occupancy grid, a read-only `uint8` array over the task's axes (in task order),
    /// 1 where some checked pair comes within delta. A view of the C-space's own memory.
    #[getter]
    fn occupancy<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let me = slf.get();
        CSpace::view(slf, me.inner.occupancy(), me.inner.shape())
    }

    /// Each pair's factor (fast engine only), keyed `"a--b"`: a read-only `uint8` array over
    /// the pair's own axes (`meta["factors"][k]["axes"]`), 1 where that pair collides.
    #[getter]
    fn factors<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        let me = slf.get();
        let dict = PyDict::new(slf.py());
        for (meta, cells) in me.inner.meta().factors.iter().zip(me.inner.factors()) {
            let shape = meta
                .axes
                .iter()
                .map(|&k| me.inner.meta().axes[k].count)
                .collect();
            dict.set_item(
                format!("{}--{}", meta.a, meta.b),
                CSpace::view(slf, cells, shape)?,
            )?;
        }
        Ok(dict)
    }

    /// How the C-space was made: the task, axes, delta, spacing, method, engine, input hash,
    /// bodies, pairs, factor summaries and timings, as stored in the file.
    #[getter]
    fn meta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.meta())
    }

    /// The shape of the occupancy grid, a tuple as numpy's shapes are.
    #[getter]
    fn shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        pyo3::types::PyTuple::new(py, self.inner.shape())
    }

    /// The pairs `(a, b)` that block the cell at `config` (task units, on the grid); empty
    /// for a free cell. From the factors; a C-space without them (`occupancy_only=True`, the
    /// reference engine) needs `scene`, the scene it was computed for, at whose cell the
    /// fast engine finds them.
    #[pyo3(signature = (config, scene=None))]
    fn blocking(
        &self,
        py: Python<'_>,
        config: Vec<f64>,
        scene: Option<&Scene>,
    ) -> PyResult<Vec<(String, String)>> {
        let index = self.inner.cell_of(&config, "config").map_err(raise)?;
        if let Some(scene) = scene {
            cspace::planning::check_cspace_matches(
                &scene.inner,
                self.inner.meta(),
                "cspace".as_ref(),
            )
            .map_err(raise)?;
        }
        let namer = cspace::planning::BlockingPairs::with_oracles(
            &self.inner,
            scene.map(|s| &s.inner),
            |_, method| {
                scene
                    .expect("an oracle is asked for with a scene")
                    .oracles
                    .get(method, false)
            },
        );
        if !namer.can_name() {
            return Err(value_error(
                py,
                |t| &t.setting,
                format!(
                "this C-space holds no pair factors (engine `{}`{}): pass scene=, the Scene it \
                 was computed for, to have the fast engine name the pairs{}",
                self.inner.meta().engine,
                if self.inner.meta().engine == "fast" {
                    ", occupancy_only=True"
                } else {
                    ""
                },
                if self.inner.meta().variant == Variant::PaperLiteral.name() {
                    " (not for the paper's CheckLap as printed, which it does not reproduce: \
                     use Scene.query(config, paper_literal=True))"
                } else {
                    ""
                }
            ),
            ));
        }
        // One cell: milliseconds, under the GIL (the oracle was built, or taken from the
        // scene's, above).
        let (_, pairs) = namer.at(&index).map_err(raise)?;
        Ok(pairs.into_iter().map(|p| (p.a, p.b)).collect())
    }

    /// The section over `axes` (0-based axis indices, in the order the section's array takes
    /// them) through the grid cell of `at` (task units, one value per axis; the values on
    /// `axes` are ignored). Returns `(labels, names)`: `labels` an array over the section's
    /// axes, 0 for a free cell, `k + 1` for a cell blocked first by pair `names[k]`, 65535
    /// for an occupied cell whose pair is unknown (a file without factors, unless `scene`,
    /// the scene it was computed for, is given: the fast engine then finds the pairs, and
    /// `names` are the scene's pairs).
    #[pyo3(signature = (axes, at, scene=None))]
    fn section<'py>(
        &self,
        py: Python<'py>,
        axes: Vec<usize>,
        at: Vec<f64>,
        scene: Option<&Scene>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let n = self.inner.meta().axes.len();
        let mut seen = axes.clone();
        seen.sort_unstable();
        seen.dedup();
        if axes.is_empty() || seen.len() != axes.len() || seen.last().is_some_and(|&k| k >= n) {
            return Err(raise(Error::Setting {
                setting: cspace::Setting::Axes,
                message: format!("{axes:?}: give distinct axis indices from 0 to {}", n - 1),
            }));
        }
        let mut config = at;
        if config.len() == n {
            // The section's own axes are free: any value on the grid stands for them.
            for &k in &axes {
                config[k] = self.inner.meta().axes[k].start;
            }
        }
        let index = self.inner.cell_of(&config, "at").map_err(raise)?;
        let naming = match scene {
            Some(scene) => {
                cspace::planning::check_cspace_matches(
                    &scene.inner,
                    self.inner.meta(),
                    "cspace".as_ref(),
                )
                .map_err(raise)?;
                cspace::planning::BlockingPairs::with_oracles(
                    &self.inner,
                    Some(&scene.inner),
                    |_, method| scene.oracles.get(method, false),
                )
                .naming_oracle()
                .cloned()
            }
            None => None,
        };
        let cancel = AtomicBool::new(false);
        let stored = &self.inner;
        let section = off_the_gil(
            py,
            &cancel,
            || cspace::explore::stored_section(stored, naming.as_deref(), &axes, &index),
            |_| Ok(()),
        )?;
        let labels = PyArray::from_vec(py, section.labels).reshape(section.shape)?;
        PyTuple::new(
            py,
            [
                labels.into_any(),
                section.names.into_pyobject(py)?.into_any(),
            ],
        )
    }

    /// Writes the C-space to `path` (`.npz`, as `cspace compute --out` writes it), through a
    /// temporary file: an existing file is replaced only once the new one is whole.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        // The format is the suffix's: an `.npz` under another name would be refused by
        // `cspace.load`, which reads by suffix too.
        if path
            .extension()
            .is_none_or(|e| !e.eq_ignore_ascii_case("npz"))
        {
            return Err(raise(cspace::Error::Output {
                path: path.clone(),
                flag: "path".into(),
                message: "save writes a .npz file: give a name ending in .npz (a Zarr store is \
                          computed into unit by unit: Scene.store_units, run_unit and \
                          finish_store, or cspace.distributed.compute)"
                    .into(),
            }));
        }
        let inputs = [PathBuf::from(&self.inner.meta().task)];
        cspace::files::check_output(&path, "path", &inputs).map_err(raise)?;
        let cancel = AtomicBool::new(false);
        off_the_gil(py, &cancel, || self.inner.write_npz(&path), |_| Ok(()))
    }

    /// Pickled as its `.npz` bytes (what `save` writes), read back and checked as `load`
    /// reads a file: `multiprocessing` and Dask move C-spaces between processes.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("cspace._cspace")?.getattr("_cspace_from_npz")?;
        let bytes = pyo3::types::PyBytes::new(py, &self.inner.npz_bytes());
        PyTuple::new(py, [restore, PyTuple::new(py, [bytes])?.into_any()])
    }

    fn __repr__(&self) -> String {
        let cells = self.inner.occupancy().len();
        format!(
            "<cspace.CSpace {:?}: {} cells, {} occupied ({:.2}%), {} method, {} engine>",
            self.inner.shape(),
            cells,
            self.inner.meta().occupied_cells,
            100.0 * self.inner.meta().occupied_cells as f64 / cells.max(1) as f64,
            self.inner.meta().method,
            self.inner.meta().engine
        )
    }
}
