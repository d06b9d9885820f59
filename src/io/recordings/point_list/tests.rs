//! Point lists as tracker software writes them, naming rules and tables.
use super::super::damaged_copies;
use super::*;

fn rule(pattern: &str) -> NamingRule {
    pattern.parse().expect("a valid rule")
}

fn placed(joint: u32, pose: u32, marker: &str) -> Option<Placement> {
    Some(Placement {
        joint,
        pose,
        marker: marker.to_owned(),
    })
}

fn read(text: &str, pattern: &str, unit: LengthUnit) -> Result<PointList, ReadError> {
    read_point_list(
        text.as_bytes(),
        &Naming::Rule(rule(pattern)),
        unit,
        &Limits::default(),
    )
}

fn error_at(text: &str) -> (u64, Option<usize>) {
    let error = read(text, "J{joint}_P{pose}_{marker}", LengthUnit::Millimetre)
        .expect_err("the list is broken");
    (error.line, error.column)
}

#[test]
fn rules_place_names() {
    let standard = rule("J{joint}_P{pose}_{marker}");
    assert_eq!(standard.place("J3_P10_A"), placed(3, 10, "A"));
    assert_eq!(standard.place("j03_p2_L_1"), placed(3, 2, "L_1"));
    assert_eq!(standard.place("J3_Px_A"), None);
    assert_eq!(standard.place("J3_P1_"), None);
    assert_eq!(standard.place("Base1"), None);
    let marker_first = rule("{marker}-{joint}.{pose}");
    assert_eq!(marker_first.place("nest-a-2.7"), placed(2, 7, "nest-a"));
    assert_eq!(
        rule("{pose}/{marker}/{joint}").place("4/x/1"),
        placed(1, 4, "x")
    );
}

#[test]
fn bad_rules_say_why() {
    for pattern in [
        "J{joint}_P{pose}",
        "J{joint}{pose}_{marker}",
        "J{joint}_P{pose}_{marker}_{joint}",
        "J{axis}_P{pose}_{marker}",
        "J{joint_P{pose}_{marker}",
        "J}{joint}_P{pose}_{marker}",
    ] {
        assert!(pattern.parse::<NamingRule>().is_err(), "{pattern}");
    }
    let error = "J{joint}_{pose}".parse::<NamingRule>().unwrap_err();
    assert_eq!(
        error.to_string(),
        "naming rule 'J{joint}_{pose}': it has no {marker}; write it as, e.g., J{joint}_P{pose}_{marker}"
    );
}

#[test]
fn reads_comma_lists_with_header_and_units() {
    let text = "# exported by the tracker\r\nName,X [m],Y [m],Z [m]\r\nJ1_P0_A,0.5,0.25,1\r\nBASE,0,0,0\r\n";
    let list = read(text, "J{joint}_P{pose}_{marker}", LengthUnit::Metre).unwrap();
    assert_eq!(
        list.rows,
        [PointRow {
            joint: 1,
            pose: 0,
            marker: "A".into(),
            name: "J1_P0_A".into(),
            position_mm: [500.0, 250.0, 1000.0],
            line: 3,
        }]
    );
    assert_eq!(
        list.unplaced,
        [UnplacedPoint {
            name: "BASE".into(),
            line: 4
        }]
    );
    let error = read(text, "J{joint}_P{pose}_{marker}", LengthUnit::Millimetre).unwrap_err();
    assert_eq!((error.line, error.column), (2, Some(2)));
    assert!(error.hint.contains("--units m"));
}

#[test]
fn reads_every_separator() {
    let expected = [[1.5, 2.0, -3.25], [10.0, 20.0, 30.0]];
    for text in [
        "J1_P0_A\t1.5\t2\t-3.25\nJ1_P1_A\t10\t20\t30\n",
        "J1_P0_A;1,5;2;-3,25\nJ1_P1_A;10;20;30\n",
        "J1_P0_A 1.5  2 -3.25\n  J1_P1_A   10 20 30  \n",
        "J1_P0_A 1,5 2 -3,25\nJ1_P1_A 10 20 30\n",
        "// SpatialAnalyzer export\nCollection,Group,Point,X,Y,Z\nA,g,J1_P0_A,1.5,2,-3.25\nA,g,J1_P1_A,10,20,30\n",
        "A,g,J1_P0_A,1.5,2,-3.25,0.01\nA,g,J1_P1_A,10,20,30,0.01\n",
        "\"J1_P0_A\",\"1.5\",\"2\",\"-3.25\"\n\"J1_P1_A\",10,20,30\n",
        "Point list 2024-05-01\nJ1_P0_A,1.5,2,-3.25\nJ1_P1_A,10,20,30\n",
    ] {
        let list = read(text, "J{joint}_P{pose}_{marker}", LengthUnit::Millimetre)
            .unwrap_or_else(|error| panic!("{text}: {error}"));
        let positions: Vec<[f64; 3]> = list.rows.iter().map(|row| row.position_mm).collect();
        assert_eq!(positions, expected, "{text}");
    }
    let inches = read(
        "J1_P0_A,1,2,3\n",
        "J{joint}_P{pose}_{marker}",
        LengthUnit::Inch,
    )
    .unwrap();
    assert_eq!(inches.rows[0].position_mm, [25.4, 2.0 * 25.4, 3.0 * 25.4]);
}

#[test]
fn a_header_may_order_columns_its_own_way() {
    let text = "x_mm;z_mm;y_mm;Point ID\n1;3;2;J2_P5_M1\n";
    let list = read(text, "J{joint}_P{pose}_{marker}", LengthUnit::Millimetre).unwrap();
    assert_eq!(list.rows[0].position_mm, [1.0, 2.0, 3.0]);
    assert_eq!(list.rows[0].marker, "M1");
    let name_last = read(
        "X,Y,Z,Name\n1,2,3,J1_P0_A\n",
        "J{joint}_P{pose}_{marker}",
        LengthUnit::Millimetre,
    )
    .unwrap();
    assert_eq!(
        (name_last.rows[0].position_mm, name_last.rows[0].line),
        ([1.0, 2.0, 3.0], 2)
    );
    assert!(
        read(
            "Name,X,Y,Z\n",
            "J{joint}_P{pose}_{marker}",
            LengthUnit::Millimetre
        )
        .unwrap()
        .rows
        .is_empty()
    );
}

#[test]
fn errors_name_line_and_column() {
    assert_eq!(
        error_at("# c\n\nJ1_P0_A,1,2,3\nJ1_P1_A,1,x,3\n"),
        (4, Some(3))
    );
    assert_eq!(
        error_at("# c\r\n\r\nJ1_P0_A,1,2,3\r\nJ1_P1_A,1,x,3\r\n"),
        (4, Some(3))
    );
    assert_eq!(error_at("J1_P0_A\t1\t2\t3\nJ1_P1_A\t1\t2\n"), (2, Some(4)));
    assert_eq!(error_at("J1_P0_A,1,2,3\n\nJ1_P0_A,4,5,6\n"), (3, Some(1)));
    assert_eq!(error_at("J1_P0_A,1,2,3\nj1_p0_A,4,5,6\n"), (2, Some(1)));
    assert_eq!(error_at("J1_P0_A,1,2,3\n,4,5,6\n"), (2, Some(1)));
    assert_eq!(error_at("Name,X,Y,Z\nno numbers here\n"), (2, Some(2)));
    assert_eq!(error_at("just a title\n"), (1, None));
    assert_eq!(error_at("X,Y,Z,Code\n1,2,3,J1_P0_A\n"), (1, Some(1)));
    assert_eq!(error_at("Title\nJ1_P0_A,1,2\n"), (2, None));
    // Beyond the coordinate range of every input (1e9 mm), here in the list's unit.
    assert_eq!(error_at("J1_P0_A,1,2,3\nJ1_P1_A,1,2e9,3\n"), (2, Some(3)));
}

#[test]
fn tables_place_names() {
    let table_text = "# side table\nname,joint,pose,marker\nT1,2,0,A\nT2,2,1,A\n";
    let table = NameTable::read(table_text.as_bytes(), &Limits::default()).unwrap();
    assert_eq!(table.place("T2").cloned(), placed(2, 1, "A"));
    let without_header = NameTable::read(b"T1;2;0;A\n", &Limits::default()).unwrap();
    assert_eq!(without_header.place("T1").cloned(), placed(2, 0, "A"));
    let reordered =
        NameTable::read(b"pose,marker,name,joint\n3,B,T9,1\n", &Limits::default()).unwrap();
    assert_eq!(reordered.place("T9").cloned(), placed(1, 3, "B"));
    let point_headed = NameTable::read(
        b"Point ID;Joint;Pose;Marker
SP01;4;2;C
",
        &Limits::default(),
    )
    .unwrap();
    assert_eq!(point_headed.place("SP01").cloned(), placed(4, 2, "C"));

    let list = read_point_list(
        b"T1 1 2 3\nT2 4 5 6\nT3 7 8 9\n",
        &Naming::Table(table),
        LengthUnit::Millimetre,
        &Limits::default(),
    )
    .unwrap();
    assert_eq!(list.rows.len(), 2);
    assert_eq!(
        (list.rows[1].joint, list.rows[1].pose, list.rows[1].line),
        (2, 1, 2)
    );
    assert_eq!(list.unplaced[0].name, "T3");
}

#[test]
fn table_errors_name_line_and_column() {
    let error_at = |text: &str| {
        let error = NameTable::read(text.as_bytes(), &Limits::default()).unwrap_err();
        (error.line, error.column)
    };
    assert_eq!(
        error_at("# t\r\nname,joint,pose,marker\r\nT1,x,0,A\r\n"),
        (3, Some(2))
    );
    assert_eq!(error_at("name,joint,pose\nT1,1,0\n"), (1, None));
    assert_eq!(error_at("T1,1,0,A\nT1,1,1,A\n"), (2, Some(1)));
    assert_eq!(error_at("T1,1,0,A\nT2,1,0,A\n"), (2, None));
    assert_eq!(error_at("T1,1,0\n"), (1, Some(4)));
}

#[test]
fn no_damaged_input_panics() {
    let naming = Naming::Rule(rule("J{joint}_P{pose}_{marker}"));
    let list = "# c\nName;X [mm];Y;Z\nJ1_P0_A;1,5;2;3\n\"J1_P1_A\";4;5;6\n";
    for bytes in damaged_copies(list.as_bytes(), 5000) {
        let _ = read_point_list(&bytes, &naming, LengthUnit::Millimetre, &Limits::default());
        let _ = NameTable::read(&bytes, &Limits::default());
    }
    let table = "name,joint,pose,marker\nT1,2,0,A\n\"T,2\",2,1,B\n";
    for bytes in damaged_copies(table.as_bytes(), 3000) {
        let _ = NameTable::read(&bytes, &Limits::default());
    }
    for pattern in ["J{joint}_P{pose}_{marker}", "{marker}{{}}_{pose}}{joint"] {
        for bytes in damaged_copies(pattern.as_bytes(), 2000) {
            if let Ok(rule) = String::from_utf8_lossy(&bytes).parse::<NamingRule>() {
                let _ = rule.place("J1_P2_A");
                let _ = rule.place("");
            }
        }
    }
}
