#![doc = include_str!("../README.md")]

mod ensemble_markdown;
mod error;
mod folder_files;
mod frame_store;
mod json_file;
mod lab_outputs;
mod output_folder;
mod plots;
mod recorder;
mod report;
#[cfg(test)]
mod test_record;
mod vtk;
mod vtk_series;
mod vtu;

// the output folder and its report
pub use error::{OutputError, Result};
pub use folder_files::curves_csv;
pub use output_folder::{write_ensemble_outputs, write_family_comparison, write_outputs};
pub use report::{RunMeta, Summary, family_comparison_markdown, report_markdown};
pub use vtk_series::{SeriesPlan, SeriesReplay, plan_series, write_series};

// the frames of the runs
pub use frame_store::FrameStore;
pub use recorder::{FrameRecorder, RecordedFrames, scene_frame};

// the file formats and figures
pub use ensemble_markdown::ensemble_markdown;
pub use json_file::write_json;
pub use plots::{Reference, Series, chart, percent_mpa};
pub use vtk::{
    TITLE_MAX, crack_damage, cracks_vtk, network_vtk, particles_vtk, particles_vtk_with, vtk_title,
};
pub use vtu::{Frame, Joint, base64, collection_pvd, frame_vtu, xml_escape};
