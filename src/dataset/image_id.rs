//! Image ids: split index (1 train, 2 valid, 3 test, 4 challenge) + 3-digit sequence number +
//! 6-digit 1-based frame number, as a 10-character string ("2021000001").

use std::fmt;
use std::str::FromStr;

/// A dataset split.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Split {
    Train,
    Valid,
    Test,
    Challenge,
}

impl Split {
    pub const ALL: [Split; 4] = [Split::Train, Split::Valid, Split::Test, Split::Challenge];

    pub fn as_str(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Valid => "valid",
            Split::Test => "test",
            Split::Challenge => "challenge",
        }
    }

    /// The leading digit of this split's image ids.
    pub fn index(self) -> u32 {
        match self {
            Split::Train => 1,
            Split::Valid => 2,
            Split::Test => 3,
            Split::Challenge => 4,
        }
    }
}

impl FromStr for Split {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Split::ALL
            .iter()
            .copied()
            .find(|x| x.as_str() == s)
            .ok_or_else(|| {
                format!("unknown split {s:?} (expected train, valid, test or challenge)")
            })
    }
}

impl fmt::Display for Split {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A structured image id.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ImageId {
    pub split_index: u32,
    pub sequence: u32,
    /// 1-based frame number.
    pub frame: u32,
}

impl ImageId {
    pub fn new(split: Split, sequence: u32, frame: u32) -> Self {
        ImageId {
            split_index: split.index(),
            sequence,
            frame,
        }
    }

    /// Parses a 10-digit image id.
    pub fn parse(s: &str) -> Option<ImageId> {
        if s.len() != 10 || !s.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        Some(ImageId {
            split_index: s[0..1].parse().ok()?,
            sequence: s[1..4].parse().ok()?,
            frame: s[4..10].parse().ok()?,
        })
    }
}

impl fmt::Display for ImageId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}{:03}{:06}",
            self.split_index, self.sequence, self.frame
        )
    }
}

/// The official evaluator's reading of a prediction image id that is not 10 characters long:
/// its last 4 characters are a 0-based frame index (None when they are not a number).
pub fn legacy_frame_index(image_id: &str) -> Option<u64> {
    let chars: Vec<char> = image_id.chars().collect();
    let tail: String = chars[chars.len().saturating_sub(4)..].iter().collect();
    tail.trim().parse().ok()
}

/// The sequence number of a sequence folder name ("SNGS-021" -> 21).
pub fn sequence_number(name: &str) -> Option<u32> {
    name.rsplit('-').next()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_and_parses_the_documented_example() {
        let id = ImageId::new(Split::Valid, 21, 1);
        assert_eq!(id.to_string(), "2021000001");
        assert_eq!(ImageId::parse("2021000001"), Some(id));
        assert_eq!(ImageId::parse("202100001"), None);
        assert_eq!(ImageId::parse("20210000a1"), None);
        assert_eq!(sequence_number("SNGS-021"), Some(21));
        assert_eq!("challenge".parse::<Split>().unwrap().index(), 4);
        assert!("val".parse::<Split>().is_err());
    }
}
