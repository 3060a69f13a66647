//! The VTK readers on files built here by hand, in the encodings LIGGGHTS does not write
//! (appended data, 64-bit headers, big-endian, several blocks, legacy 4.2 cells, SCALARS),
//! and on every cut of a valid file (an error, never a panic).

use std::io::Write as _;
use std::path::Path;

use base64::Engine as _;

use super::*;

const PTS: [[f64; 3]; 3] = [
    [0.1, 0.2, 0.3],
    [0.123_456_789_012_345_6, -1e-3, 2.5],
    [1.0 / 3.0, 2.0 / 3.0, 1e-9],
];

fn b64(b: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(b)
}

fn le_f64(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn flat() -> Vec<f64> {
    PTS.iter().flatten().copied().collect()
}

fn check(p: &Points) {
    assert_eq!(p.xyz, PTS.to_vec());
    assert!(!p.xyz_f32);
    let names: Vec<&str> = p.arrays.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["id", "type", "radius"]);
    assert_eq!(p.arrays[0].values, [7.0, 8.0, 9.0]);
    assert_eq!(p.arrays[1].values, [1.0, 2.0, 1.0]);
    assert_eq!(p.arrays[2].values, [0.01, 0.02, 0.015]);
}

/// `(name, VTK type, values)` of the three point arrays and the points.
fn arrays() -> Vec<(&'static str, &'static str, Vec<u8>, usize)> {
    vec![
        (
            "id",
            "Int64",
            [7i64, 8, 9].iter().flat_map(|x| x.to_le_bytes()).collect(),
            1,
        ),
        (
            "type",
            "Int32",
            [1i32, 2, 1].iter().flat_map(|x| x.to_le_bytes()).collect(),
            1,
        ),
        ("radius", "Float64", le_f64(&[0.01, 0.02, 0.015]), 1),
    ]
}

fn xml(body_points: &str, body_data: &str, extra_attrs: &str, appended: &[u8]) -> Vec<u8> {
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" {extra_attrs}>\n<PolyData>\n<Piece NumberOfPoints=\"3\" NumberOfVerts=\"0\">\n<PointData>\n{body_data}</PointData>\n<Points>\n{body_points}</Points>\n</Piece>\n</PolyData>\n"
    )
    .into_bytes();
    if !appended.is_empty() {
        s.extend_from_slice(appended);
    }
    s.extend_from_slice(b"</VTKFile>\n");
    s
}

/// VTK 9 writes InformationKey children into a DataArray (empty ones, and ones with
/// `Value` children and text); a CellData section may come before the Points. Neither moves
/// a value: before the fix an empty child swallowed the rest of the file's arrays.
#[test]
fn information_keys_and_cell_data_move_no_value() {
    let info_empty = "<InformationKey name=\"UNITS\" location=\"vtkDataArray\"/>";
    let info_full = "<InformationKey name=\"L2_NORM_RANGE\" location=\"vtkDataArray\" length=\"2\"><Value index=\"0\">99</Value><Value index=\"1\">98</Value></InformationKey>";
    let ascii = |ty: &str, name: &str, comps: usize, vals: &str, child: &str| {
        format!(
            "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">{child}\n{vals}\n</DataArray>\n"
        )
    };
    let data = ascii("Int64", "id", 1, "7 8 9", info_empty)
        + &ascii("Int32", "type", 1, "1 2 1", info_full)
        + &ascii("Float64", "radius", 1, "0.01 0.02 0.015", info_empty);
    let pts = flat()
        .iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(" ");
    let points = ascii("Float64", "Points", 3, &pts, info_full);
    let f = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"3\" NumberOfCells=\"0\">\n<PointData>\n{data}</PointData>\n<CellData>\n{}</CellData>\n<Points>\n{points}</Points>\n<Cells>\n{}</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n",
        ascii("Float64", "cell_value", 1, "", info_empty),
        ascii("Int64", "connectivity", 1, "", "")
    );
    check(&read_points(f.as_bytes(), Path::new("t_1.vtu")).unwrap());
}

#[test]
fn appended_raw_with_64_bit_headers() {
    let mut data = Vec::new();
    let mut decl = String::new();
    for (name, ty, bytes, _) in arrays() {
        decl += &format!(
            "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"appended\" offset=\"{}\"/>\n",
            data.len()
        );
        data.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        data.extend_from_slice(&bytes);
    }
    let pts = le_f64(&flat());
    let points = format!(
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{}\"/>\n",
        data.len()
    );
    data.extend_from_slice(&(pts.len() as u64).to_le_bytes());
    data.extend_from_slice(&pts);
    let mut app = b"<AppendedData encoding=\"raw\">\n_".to_vec();
    app.extend_from_slice(&data);
    app.extend_from_slice(b"\n</AppendedData>\n");
    let f = xml(
        &points,
        &decl,
        "byte_order=\"LittleEndian\" header_type=\"UInt64\"",
        &app,
    );
    check(&read_points(&f, Path::new("t_1.vtp")).unwrap());
}

#[test]
fn big_endian_appended_base64() {
    let be = |b: &[u8], size: usize| -> Vec<u8> {
        b.chunks(size)
            .flat_map(|c| c.iter().rev().copied())
            .collect()
    };
    let mut text = String::new();
    let mut decl = String::new();
    for (name, ty, bytes, _) in arrays() {
        let size = if ty == "Int32" { 4 } else { 8 };
        decl += &format!(
            "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"appended\" offset=\"{}\"/>\n",
            text.len()
        );
        let mut one = (bytes.len() as u32).to_be_bytes().to_vec();
        one.extend(be(&bytes, size));
        text += &b64(&one);
    }
    let points = format!(
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{}\"/>\n",
        text.len()
    );
    let pts = le_f64(&flat());
    let mut one = (pts.len() as u32).to_be_bytes().to_vec();
    one.extend(be(&pts, 8));
    text += &b64(&one);
    let app = format!("<AppendedData encoding=\"base64\">\n   _{text}\n</AppendedData>\n");
    let f = xml(&points, &decl, "byte_order=\"BigEndian\"", app.as_bytes());
    check(&read_points(&f, Path::new("t_1.vtp")).unwrap());
}

/// Header and blocks of a compressed array, base64-encoded separately as VTK does.
fn compressed(bytes: &[u8], block: usize, lz4: bool) -> String {
    let mut header: Vec<u32> = Vec::new();
    let mut body = Vec::new();
    let chunks: Vec<&[u8]> = bytes.chunks(block).collect();
    header.push(chunks.len() as u32);
    header.push(block as u32);
    header.push((bytes.len() % block) as u32);
    for c in &chunks {
        let z = if lz4 {
            lz4_flex::block::compress(c)
        } else {
            let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
            e.write_all(c).unwrap();
            e.finish().unwrap()
        };
        header.push(z.len() as u32);
        body.extend(z);
    }
    let h: Vec<u8> = header.iter().flat_map(|x| x.to_le_bytes()).collect();
    b64(&h) + &b64(&body)
}

#[test]
fn compressed_binary_in_several_blocks() {
    for (lz4, name) in [
        (false, "vtkZLibDataCompressor"),
        (true, "vtkLZ4DataCompressor"),
    ] {
        let mut decl = String::new();
        for (n, ty, bytes, _) in arrays() {
            decl += &format!(
                "<DataArray type=\"{ty}\" Name=\"{n}\" format=\"binary\">\n  {}\n</DataArray>\n",
                compressed(&bytes, 16, lz4)
            );
        }
        let points = format!(
            "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">{}<InformationKey name=\"x\"><Value index=\"0\">99</Value></InformationKey></DataArray>\n",
            compressed(&le_f64(&flat()), 16, lz4)
        );
        let f = xml(&points, &decl, &format!("compressor=\"{name}\""), b"");
        check(&read_points(&f, Path::new("t_1.vtp")).unwrap());
    }
}

#[test]
fn legacy_4_2_ascii_with_scalars_and_vectors() {
    let f = "# vtk DataFile Version 4.2\n\nASCII\nDATASET POLYDATA\nPOINTS 3 double\n\
        0.1 0.2 0.3 0.1234567890123456 -0.001 2.5\n0.3333333333333333 0.6666666666666666 1e-9\n\
        VERTICES 3 6\n1 0\n1 1\n1 2\nPOINT_DATA 3\nSCALARS id long 1\nLOOKUP_TABLE default\n7 8 9\n\
        SCALARS type int\nLOOKUP_TABLE default\n1 2 1\nVECTORS v double\n0 0 0 1 1 1 2 2 2\n\
        FIELD FieldData 1\nradius 1 3 double\n0.01 0.02 0.015\n";
    let p = read_points(f.as_bytes(), Path::new("t_1.vtk")).unwrap();
    assert_eq!(p.xyz, PTS.to_vec());
    let (ids, types, r) = particle_columns(&p, Path::new("t_1.vtk")).unwrap();
    assert_eq!(
        (ids, types, r),
        (vec![7, 8, 9], vec![1, 2, 1], vec![0.01, 0.02, 0.015])
    );
}

#[test]
fn legacy_binary_unstructured_grid_with_double_points() {
    let mut f =
        b"# vtk DataFile Version 3.0\nx\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 double\n"
            .to_vec();
    f.extend(flat().iter().flat_map(|x| x.to_be_bytes()));
    f.extend_from_slice(b"\nCELLS 3 6\n");
    f.extend([1i32, 0, 1, 1, 1, 2].iter().flat_map(|x| x.to_be_bytes()));
    f.extend_from_slice(b"\nCELL_TYPES 3\n");
    f.extend([1i32, 1, 1].iter().flat_map(|x| x.to_be_bytes()));
    f.extend_from_slice(b"\nPOINT_DATA 3\nFIELD FieldData 3\nid 1 3 int\n");
    f.extend([7i32, 8, 9].iter().flat_map(|x| x.to_be_bytes()));
    f.extend_from_slice(b"\ntype 1 3 int\n");
    f.extend([1i32, 2, 1].iter().flat_map(|x| x.to_be_bytes()));
    f.extend_from_slice(b"\ndiameter 1 3 double\n");
    f.extend([0.02f64, 0.04, 0.03].iter().flat_map(|x| x.to_be_bytes()));
    f.push(b'\n');
    let p = read_points(&f, Path::new("t_1.vtk")).unwrap();
    assert_eq!(p.xyz, PTS.to_vec());
    let (ids, _, r) = particle_columns(&p, Path::new("t_1.vtk")).unwrap();
    assert_eq!((ids, r), (vec![7, 8, 9], vec![0.01, 0.02, 0.015]));
}

#[test]
fn every_cut_of_a_file_is_an_error_not_a_panic() {
    let mut decl = String::new();
    for (n, ty, bytes, _) in arrays() {
        decl += &format!(
            "<DataArray type=\"{ty}\" Name=\"{n}\" format=\"binary\">{}</DataArray>\n",
            compressed(&bytes, 16, false)
        );
    }
    let points = format!(
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">{}</DataArray>\n",
        compressed(&le_f64(&flat()), 16, false)
    );
    let f = xml(&points, &decl, "compressor=\"vtkZLibDataCompressor\"", b"");
    for cut in 0..f.len() {
        let _ = read_points(&f[..cut], Path::new("t_1.vtp"));
    }
    // Corrupt bytes in the data: errors, not panics.
    for k in (0..f.len()).step_by(7) {
        let mut g = f.clone();
        g[k] = b'#';
        let _ = read_points(&g, Path::new("t_1.vtp"));
    }
    let legacy = b"# vtk DataFile Version 5.1\nx\nBINARY\nDATASET POLYDATA\nPOINTS 3 float\n";
    let mut l = legacy.to_vec();
    l.extend([0u8; 36]);
    l.extend_from_slice(
        b"\nPOINT_DATA 3\nFIELD FieldData 1\nid 1 3 int\n\0\0\0\x01\0\0\0\x02\0\0\0\x03\n",
    );
    assert!(read_points(&l, Path::new("t_1.vtk")).is_ok());
    for cut in 0..l.len() {
        let _ = read_points(&l[..cut], Path::new("t_1.vtk"));
    }
}
