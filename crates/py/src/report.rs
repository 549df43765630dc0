//! `idlearn.Report`: a benchmark's result, its table and the files `idlearn bench` writes.

use std::path::PathBuf;

use harness::bench::Report;
use pyo3::prelude::*;

use crate::convert;
use crate::error;

/// A benchmark's result, as `idlearn bench` writes it: `runs` (one dict per run, `runs.json`),
/// `summary` (the statistics and settings, `summary.json`), and the table as text.
#[pyclass(module = "idlearn", name = "Report", frozen)]
pub struct PyReport {
    report: Report,
}

impl From<Report> for PyReport {
    fn from(report: Report) -> Self {
        Self { report }
    }
}

impl PyReport {
    /// The report.
    pub(crate) fn report(&self) -> &Report {
        &self.report
    }
}

#[pymethods]
impl PyReport {
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickle::Reduced<'py>> {
        crate::pickle::reduce(py, "Report", &self.report)
    }

    /// The report of a whole benchmark from the reports of its parts (`bench(part=(i, n))` for
    /// every `i` of `0..n`, in any order), as one `bench` of the whole plan gives it, byte for
    /// byte; raises `InputError` for reports that are not the parts of one plan.
    #[staticmethod]
    fn merge(parts: Vec<PyRef<'_, PyReport>>) -> PyResult<PyReport> {
        let parts = parts.iter().map(|p| p.report.clone()).collect();
        Report::merge(parts)
            .map(PyReport::from)
            .map_err(error::harness)
    }

    /// One dict per run, in plan order, as in `runs.json` (a diverged run has `status`
    /// `"diverged"`, its `error`, and `None` metrics).
    #[getter]
    fn runs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let bytes = serde_json::to_vec(&self.report.runs)
            .map_err(|e| error::Error::new_err(format!("serialising runs: {e}")))?;
        convert::json(py, &bytes)
    }

    /// The statistics per case and controller and the settings, as in `summary.json`.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let bytes = serde_json::to_vec(&self.report.summary)
            .map_err(|e| error::Error::new_err(format!("serialising the summary: {e}")))?;
        convert::json(py, &bytes)
    }

    /// `complete`, or `interrupted` when the benchmark stopped early.
    #[getter]
    fn status(&self) -> &'static str {
        match self.report.summary.status {
            harness::bench::BenchStatus::Complete => "complete",
            harness::bench::BenchStatus::Interrupted => "interrupted",
        }
    }

    /// The whole report as JSON text (`{"runs": [...], "summary": {...}}`).
    fn to_json(&self) -> PyResult<String> {
        let bytes = self.report.to_json().map_err(error::harness)?;
        String::from_utf8(bytes).map_err(|e| error::Error::new_err(e.to_string()))
    }

    /// Table III as `idlearn bench` prints it.
    fn table(&self) -> String {
        self.report.text()
    }

    /// Table III as `table3.md`.
    fn markdown(&self) -> String {
        self.report.markdown()
    }

    /// `runs.csv`.
    fn runs_csv(&self) -> String {
        self.report.runs_csv()
    }

    /// Writes `runs.csv`, `runs.json`, `summary.json` and `table3.md` into `out` (created if
    /// missing), each atomically, as `idlearn bench --out` does.
    fn write(&self, py: Python<'_>, out: PathBuf) -> PyResult<()> {
        py.detach(|| {
            harness::output::prepare_dir(&out)
                .and_then(|()| self.report.write(&out))
                .map_err(error::harness)
        })
    }

    fn __repr__(&self) -> String {
        let s = &self.report.summary;
        format!(
            "Report({} runs, {} cases, seed {}, {})",
            s.runs_completed,
            s.cases.len(),
            s.seed,
            self.status()
        )
    }
}
