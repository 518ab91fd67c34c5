//! A numeric CSV with cells in every shape the fast reader takes (plain decimals of 1 to 20
//! digits, any sign and point position, leading zeros, a point with digits on one side only) and some it leaves to the general one
//! (exponents, blanks, long mantissas), with the value each cell must read as: the standard
//! library's correctly rounded parse of its text. Shared by the native test and the wasm one
//! (where the fast reader is the vector one).

/// (the text, `values[column][row]`), 4 columns, comma separated, CRLF on some lines.
pub fn numeric_csv(rows: usize, mut seed: u64) -> (Vec<u8>, Vec<Vec<f64>>) {
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let mut text = String::from("a,b,c,d\n");
    let mut values: Vec<Vec<f64>> = (0..4).map(|_| Vec::with_capacity(rows)).collect();
    for _ in 0..rows {
        for (column, values) in values.iter_mut().enumerate() {
            let cell = cell(&mut next);
            values.push(cell.trim().parse::<f64>().unwrap());
            text.push_str(&cell);
            text.push_str(if column < 3 {
                ","
            } else if next() % 9 == 0 {
                "\r\n"
            } else {
                "\n"
            });
        }
    }
    (text.into_bytes(), values)
}

fn cell(next: &mut impl FnMut() -> u64) -> String {
    let digits = |n: u64, next: &mut dyn FnMut() -> u64| -> String {
        (0..n)
            .map(|_| char::from(b'0' + (next() % 10) as u8))
            .collect()
    };
    let sign = ["", "-", "+", "-", ""][(next() % 5) as usize];
    match next() % 16 {
        0 => format!("{sign}{}e{}", digits(1 + next() % 6, next), next() % 40),
        // A point with digits on one side only ("5.", ".25"), as the general reader takes.
        3 if next() % 2 == 0 => format!("{sign}{}.", digits(1 + next() % 9, next)),
        3 => format!("{sign}.{}", digits(1 + next() % 9, next)),
        1 => format!(
            " {sign}{}.{}",
            digits(1 + next() % 3, next),
            digits(1 + next() % 3, next)
        ),
        2 => format!("{sign}{}", digits(1 + next() % 20, next)),
        _ => {
            let int = 1 + next() % 9;
            let frac = 1 + next() % (17 - int.min(8));
            format!("{sign}{}.{}", digits(int, next), digits(frac, next))
        }
    }
}
