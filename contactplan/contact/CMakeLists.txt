# contactplan/contact
