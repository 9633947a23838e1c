//! A native preset's lists refused at their first entry past a bound while they are read, so
//! a file of a million entries is not parsed whole (gigabytes) before a later check refuses it.

use serde::Deserialize;

/// A list entry with the most entries its list may hold and how the refusal words it.
pub(super) trait ListBound {
    /// The most entries.
    const MOST: usize;
    /// What the entries are, plural ("iso-surfaces").
    const NOUN: &'static str;
    /// Why there may be no more ("a table holds at most 64").
    fn why() -> String;
}

/// The list, refused at its [`ListBound::MOST`]` + 1`th entry.
pub(super) fn at_most<'de, D, T>(deserializer: D) -> Result<Vec<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de> + ListBound,
{
    struct Bounded<T>(std::marker::PhantomData<T>);
    impl<'de, T: Deserialize<'de> + ListBound> serde::de::Visitor<'de> for Bounded<T> {
        type Value = Vec<T>;

        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "a list of at most {} {}", T::MOST, T::NOUN)
        }

        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = Vec::new();
            while let Some(entry) = seq.next_element::<T>()? {
                if out.len() == T::MOST {
                    return Err(serde::de::Error::custom(format!(
                        "more than {} {}; {}",
                        T::MOST,
                        T::NOUN,
                        T::why()
                    )));
                }
                out.push(entry);
            }
            Ok(out)
        }
    }
    deserializer.deserialize_seq(Bounded(std::marker::PhantomData))
}
