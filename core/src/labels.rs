//! Labels carried by the dataset's file names:
//! `dataset-N_{content}_{style}_{take}` (e.g. `dataset-2_walk-turn-left_elderly_012`).

/// What a clip's name says about it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ClipLabels {
    /// `dataset-1` or `dataset-2`.
    pub dataset: String,
    /// walk, walk-back, walk-left, walk-right, walk-turn-left, run, dash, ...
    pub content: String,
    /// normal, active, elderly, ... (the style vocabulary).
    pub style: String,
    pub take: String,
}

/// Parses a clip name (a file stem); `None` if it does not follow the
/// dataset's pattern.
pub fn parse_clip_name(name: &str) -> Option<ClipLabels> {
    let mut parts = name.splitn(4, '_');
    let dataset = parts.next()?;
    if !dataset.starts_with("dataset-") {
        return None;
    }
    let content = parts.next()?;
    let style = parts.next()?;
    let take = parts.next()?;
    if content.is_empty() || style.is_empty() {
        return None;
    }
    Some(ClipLabels {
        dataset: dataset.to_string(),
        content: content.to_string(),
        style: style.to_string(),
        take: take.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_dataset_names() {
        let l = parse_clip_name("dataset-2_walk-turn-left_elderly_012").unwrap();
        assert_eq!(l.content, "walk-turn-left");
        assert_eq!(l.style, "elderly");
        assert_eq!(l.take, "012");
        let l = parse_clip_name("dataset-1_walk_not-confident_002").unwrap();
        assert_eq!(l.style, "not-confident");
        assert!(parse_clip_name("my_take").is_none());
    }
}
