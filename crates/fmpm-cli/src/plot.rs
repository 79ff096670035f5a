//! `fmpm plot`: columns of global archives against time, as a PNG.

use std::path::Path;

use anyhow::anyhow;
use fmpm_output::plot::{Figure, GlobalTable, Panel, Series};

use crate::cli::PlotArgs;
use crate::Failure;

/// The legend label of a file: its name without the `.global` extension.
fn default_label(path: &Path) -> String {
    path.file_stem()
        .unwrap_or(path.as_os_str())
        .to_string_lossy()
        .into_owned()
}

/// Reads the files, builds one panel per column and writes the image.
pub fn plot(args: &PlotArgs) -> Result<(), Failure> {
    let input = |e: fmpm_output::PlotError| Failure::Input(anyhow!(e));
    if args.label.len() > args.files.len() {
        return Err(Failure::Input(anyhow!(
            "{} --label values for {} file{}; give at most one per file",
            args.label.len(),
            args.files.len(),
            if args.files.len() == 1 { "" } else { "s" }
        )));
    }
    if args.y_label.len() > args.column.len() {
        return Err(Failure::Input(anyhow!(
            "{} --y-label values for {} column{}; give at most one per --column",
            args.y_label.len(),
            args.column.len(),
            if args.column.len() == 1 { "" } else { "s" }
        )));
    }
    let tables = args
        .files
        .iter()
        .map(|f| GlobalTable::read(f).map_err(input))
        .collect::<Result<Vec<_>, _>>()?;
    let labels: Vec<String> = args
        .files
        .iter()
        .enumerate()
        .map(|(i, f)| {
            args.label
                .get(i)
                .cloned()
                .unwrap_or_else(|| default_label(f))
        })
        .collect();

    let mut figure = Figure::new(args.width, args.height);
    figure.title = args.title.clone();
    figure.x_label = args.x_label.clone();
    figure.log_y = args.log_y;
    for (i, column) in args.column.iter().enumerate() {
        let mut panel = Panel {
            y_label: args.y_label.get(i).unwrap_or(column).clone(),
            series: Vec::new(),
        };
        for ((table, file), label) in tables.iter().zip(&args.files).zip(&labels) {
            let points = table.series_or_error(column, file).map_err(input)?;
            panel.series.push(Series {
                label: format!("{label}: {column}"),
                points,
            });
        }
        figure.panels.push(panel);
    }
    figure.render_png(&args.output).map_err(|e| {
        if e.is_input() {
            Failure::Input(anyhow!(e))
        } else {
            Failure::Run(anyhow!(e))
        }
    })?;
    Ok(())
}
