//! Answers of one run kept for the clicks that come back to them: a click's pictures
//! (final-gather.png, cache-lookup.png, a search step's picture and its description)
//! are drawn once per run, pixel and picture, and a repeat click, or the page asking
//! again after another click, is answered from here. Bounded: the answers drawn most
//! recently, at most [`KEPT_BYTES`] together (the oldest go first), counted in the
//! run's memory estimate ([`super::memory::reserved`]).

use std::sync::{Arc, Mutex};

/// Bytes of answers one run keeps, at most.
pub const KEPT_BYTES: u64 = 16 << 20;

/// One kept answer: its bytes, or `None` when there is nothing to draw (a pixel with
/// no final gather), which is as worth keeping as a picture.
pub type Answer = Arc<Option<Vec<u8>>>;

/// A run's kept answers, by key (the route and its parameters), oldest first.
#[derive(Default)]
pub struct Kept {
    answers: Mutex<Vec<(String, Answer)>>,
}

fn size(a: &Answer) -> u64 {
    a.as_ref().as_ref().map_or(0, |b| b.len() as u64) + 64
}

impl Kept {
    /// The answer kept under `key`, or the one `make` draws, kept from then on. Two
    /// requests for the same key at once may both draw it; the answers are the same.
    pub fn get_or<E>(
        &self,
        key: String,
        make: impl FnOnce() -> Result<Option<Vec<u8>>, E>,
    ) -> Result<Answer, E> {
        {
            let mut v = self.answers.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(i) = v.iter().position(|(k, _)| *k == key) {
                // The most recent last.
                let found = v.remove(i);
                let a = found.1.clone();
                v.push(found);
                return Ok(a);
            }
        }
        let a: Answer = Arc::new(make()?);
        let mut v = self.answers.lock().unwrap_or_else(|e| e.into_inner());
        if !v.iter().any(|(k, _)| *k == key) {
            v.push((key, a.clone()));
        }
        let mut total: u64 = v.iter().map(|(_, a)| size(a)).sum();
        while total > KEPT_BYTES && v.len() > 1 {
            total -= size(&v.remove(0).1);
        }
        Ok(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_answer_is_made_once_and_the_oldest_go_beyond_the_bound() {
        let k = Kept::default();
        let mut made = 0;
        for _ in 0..3 {
            let a = k
                .get_or::<()>("a".into(), || {
                    made += 1;
                    Ok(Some(vec![1, 2, 3]))
                })
                .unwrap();
            assert_eq!(*a, Some(vec![1, 2, 3]));
        }
        assert_eq!(made, 1);
        // Two answers of over half the bound: the first goes when the second comes.
        let big = (KEPT_BYTES / 2 + 1) as usize;
        k.get_or::<()>("b".into(), || Ok(Some(vec![0; big])))
            .unwrap();
        k.get_or::<()>("c".into(), || Ok(Some(vec![0; big])))
            .unwrap();
        let keys: Vec<String> = k
            .answers
            .lock()
            .unwrap()
            .iter()
            .map(|(k, _)| k.clone())
            .collect();
        assert_eq!(keys, ["c"]);
        // An error is not kept.
        assert_eq!(k.get_or("d".into(), || Err("no")), Err("no"));
        let mut again = false;
        k.get_or::<()>("d".into(), || {
            again = true;
            Ok(None)
        })
        .unwrap();
        assert!(again);
    }
}
