# contactplan/model
