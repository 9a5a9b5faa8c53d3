//! The tasks `camsim eval` knows, by name: the command line's task list, its help text and
//! its parser all come from [`TASKS`]. Adding a task is one line here (and its file).

use super::runner::AnyTask;
use super::{detection, edges, flow, homography, lines, matches, points, template, tracks};

/// Builds a task.
pub type Constructor = fn() -> Box<dyn AnyTask>;

/// Every task, in the order `camsim eval --help` lists them: (name, constructor). The name
/// is the task's [`super::task::TaskInfo::name`].
pub const TASKS: &[(&str, Constructor)] = &[
    ("edges", || Box::new(edges::Edges)),
    ("corners", || Box::new(points::Points::CORNERS)),
    ("blobs", || Box::new(points::Points::BLOBS)),
    ("matches", || Box::new(matches::Matches)),
    ("homography", || Box::new(homography::Homography)),
    ("lines", || Box::new(lines::Lines)),
    ("template", || Box::new(template::Template)),
    ("tracks", || Box::new(tracks::TracksTask)),
    ("flow", || Box::new(flow::Flow)),
    ("detection", || Box::new(detection::Detection)),
];

/// The task named `name`, if there is one.
pub fn find(name: &str) -> Option<Box<dyn AnyTask>> {
    TASKS.iter().find(|(n, _)| *n == name).map(|(_, new)| new())
}

/// The task names, in registry order.
pub fn names() -> impl Iterator<Item = &'static str> {
    TASKS.iter().map(|(n, _)| *n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_registry_name_is_its_tasks_own_name_and_unique() {
        for (i, (name, new)) in TASKS.iter().enumerate() {
            assert_eq!(new().describe().name, *name);
            assert!(TASKS[..i].iter().all(|(n, _)| n != name), "{name} twice");
            assert!(find(name).is_some());
        }
        assert!(find("nope").is_none());
    }
}
