//! Local repair after the full rounds: a key at the worst frame of the segment that spends
//! the most of its budget.

use super::*;

/// Local repair of a candidate over its bound: for every violation `(f, j)` (worst first),
/// the reduced channel on `j`'s chain whose local error at `f` spends the largest share of its
/// budget gets a key at `f` holding the sample there (quantised), one key per segment and
/// round; the segment is split, the rest of the channel is left as it is. Returns the keys
/// inserted.
#[allow(clippy::too_many_arguments)]
pub(super) fn split_worst(
    work: &mut [Work],
    over: &[(usize, usize, f64)],
    errors: &[f64],
    nj: usize,
    chains: &[Vec<usize>],
    of_joint: &[Vec<usize>],
    times: &[f64],
    quant: Quantize,
) -> usize {
    let mut inserted = 0;
    let mut order: Vec<&(usize, usize, f64)> = over.iter().collect();
    order.sort_by(|a, b| errors[b.0 * nj + b.1].total_cmp(&errors[a.0 * nj + a.1]));
    // per channel, the segments (by start key) split this round
    let mut split: Vec<Vec<usize>> = vec![Vec::new(); work.len()];
    for &&(f, j, _) in &order {
        let mut best: Option<(f64, usize)> = None;
        for &a in &chains[j] {
            for &wi in &of_joint[a] {
                let w = &work[wi];
                if w.exact || w.keys.binary_search(&f).is_ok() {
                    continue;
                }
                let s = w.keys.partition_point(|&k| k <= f);
                if s == 0 || s >= w.keys.len() {
                    continue;
                }
                let (ka, kc) = (w.keys[s - 1], w.keys[s]);
                let u = (times[f] - times[ka]) / (times[kc] - times[ka]);
                let g = interp_at(w.path, w.values[s - 1], w.values[s], u);
                let e = local_error(w.path, &w.levers, f, g, w.samples[f]);
                let r = if w.base[f] > 0.0 {
                    e / w.base[f]
                } else {
                    f64::INFINITY
                };
                if best.is_none_or(|(b, _)| r > b) {
                    best = Some((r, wi));
                }
            }
        }
        let Some((_, wi)) = best else { continue };
        let w = &mut work[wi];
        let s = w.keys.partition_point(|&k| k <= f);
        if split[wi].contains(&w.keys[s - 1]) {
            continue; // measured again next round
        }
        split[wi].push(w.keys[s - 1]);
        let v = if w.path == 0 {
            quant.apply(w.samples[f])
        } else {
            w.samples[f]
        };
        w.keys.insert(s, f);
        w.values.insert(s, v);
        w.dirty = true;
        w.patched = true;
        inserted += 1;
    }
    inserted
}
